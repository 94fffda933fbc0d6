//! `silentrun completions` and `silentrun man`: shell completions and manual
//! pages, generated from the same clap definition that parses the command
//! line ([`crate::args`]), so neither can drift from the options.

use crate::args::Cli;
use anyhow::{Context, Result};
use clap::CommandFactory;
use clap_complete::Shell;
use silentrun::output::write_atomic;
use std::path::Path;

/// Print the completion script for `shell` to standard output.
pub fn completions(shell: Shell) -> Result<()> {
    let mut command = Cli::command();
    clap_complete::generate(shell, &mut command, "silentrun", &mut std::io::stdout());
    Ok(())
}

/// Print the manual page silentrun(1) to standard output, or, with `out`,
/// write it and one page per subcommand (silentrun-run(1), silentrun-currents-fit(1), …).
pub fn man(out: Option<&Path>, force: bool) -> Result<()> {
    let command = Cli::command();
    let Some(dir) = out else {
        let mut page = Vec::new();
        clap_mangen::Man::new(command).render(&mut page)?;
        use std::io::Write;
        std::io::stdout().write_all(&page)?;
        return Ok(());
    };
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create the folder {}", dir.display()))?;
    let mut pages = Vec::new();
    collect_pages(command.name("silentrun"), &mut pages)?;
    // Check every target before writing any, so a refused run leaves the folder as it was.
    for (name, _) in &pages {
        let path = dir.join(name);
        anyhow::ensure!(force || !path.exists(), "{} exists; pass --force to replace it", path.display());
    }
    for (name, page) in &pages {
        write_atomic(&dir.join(name), page)?;
    }
    eprintln!("wrote {} manual pages into {}", pages.len(), dir.display());
    Ok(())
}

/// The page of `command` and, recursively, of its subcommands, named as
/// man(1) finds them: `silentrun-currents-fit.1` for `silentrun currents fit`.
fn collect_pages(command: clap::Command, pages: &mut Vec<(String, Vec<u8>)>) -> Result<()> {
    let command = {
        let mut c = command;
        c.build();
        c
    };
    let name = command.get_name().to_string();
    let mut page = Vec::new();
    clap_mangen::Man::new(command.clone()).render(&mut page)?;
    pages.push((format!("{name}.1"), page));
    for sub in command.get_subcommands().filter(|s| s.get_name() != "help") {
        collect_pages(sub.clone().name(format!("{name}-{}", sub.get_name())), pages)?;
    }
    Ok(())
}
