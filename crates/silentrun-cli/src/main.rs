//! `silentrun`: the command-line front end. A thin layer over the library:
//! it parses arguments ([`args`]) and dispatches to one module per command,
//! which calls the library and prints what happened.

use clap::Parser;
use silentrun::currents::cache::CurrentCache;
use silentrun::scenario::DEFAULT_SCENARIO_TOML;
use std::path::Path;
use std::process::ExitCode;

mod args;
mod bare_loop;
mod bench;
mod breach_cmd;
mod currents_cmd;
mod feedback;
mod interrupt;
mod manual_cmd;
mod optimal_cmd;
mod plot_cmd;
mod run_cmd;
mod scale_bench;
mod schema_cmd;
mod shard_cmd;
mod sweep_cmd;
mod vehicle_cmd;

use args::{Cli, Command};

/// `silentrun scenario`: the default scenario, to standard output or a new file.
fn scenario(out: Option<&Path>, force: bool) -> anyhow::Result<()> {
    match out {
        None => print!("{DEFAULT_SCENARIO_TOML}"),
        Some(p) => {
            anyhow::ensure!(force || !p.exists(), "{} exists; pass --force to replace it", p.display());
            silentrun::output::write_atomic(p, DEFAULT_SCENARIO_TOML.as_bytes())?;
            eprintln!("wrote {}", p.display());
        }
    }
    Ok(())
}

/// `silentrun … | head` closes stdout early: stop quietly, as other command-line
/// tools do, instead of printing a panic (println! panics on a closed pipe).
fn quiet_on_closed_pipe() {
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let message = info
            .payload()
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| info.payload().downcast_ref::<&str>().copied())
            .unwrap_or("");
        if message.contains("failed printing to stdout") && message.contains("Broken pipe") {
            std::process::exit(0);
        }
        default(info);
    }));
}

fn main() -> ExitCode {
    quiet_on_closed_pipe();
    let cli = Cli::parse();
    feedback::set_quiet(cli.quiet);
    // Prepared currents are kept across processes unless asked not to (see `--no-cache`).
    let cache = if cli.no_cache { CurrentCache::off() } else { CurrentCache::from_env() };
    CurrentCache::set_process(cache);
    interrupt::install();
    let result = match &cli.command {
        Command::Run(a) => run_cmd::run(a),
        Command::Compare(a) => run_cmd::compare(a),
        Command::Merge(a) => shard_cmd::merge(a),
        Command::Sweep(a) => sweep_cmd::sweep(a),
        Command::Optimal(a) => optimal_cmd::optimal(a),
        Command::Breach(a) => breach_cmd::breach(a),
        Command::Plot(a) => plot_cmd::plot(a),
        Command::Scenario { out, force } => scenario(out.as_deref(), *force),
        Command::Currents { command } => currents_cmd::run(command),
        Command::Vehicle(m) => vehicle_cmd::run(m),
        Command::Bench(a) => bench::bench(a),
        Command::Schema { name, out, force } => schema_cmd::schema(name.as_deref(), out.as_deref(), *force),
        Command::Completions { shell } => manual_cmd::completions(*shell),
        Command::Man { out, force } => manual_cmd::man(out.as_deref(), *force),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
