//! `silentrun plot`, and the figures of `run --plots` and `compare --plots`.

use crate::args::PlotArgs;
use anyhow::{Context, Result, bail};
use silentrun::figures::{
    FIGURES_DIR, FigureKind, FigureOptions, ImageFormat, parse_times, render_compare, render_run, write_figures,
};
use silentrun::output::{CompareOutput, RunOutput};
use std::path::Path;
use std::time::Instant;

/// The figure options of the command line.
pub fn options(a: &PlotArgs) -> Result<FigureOptions> {
    let width = a.width;
    anyhow::ensure!((400..=6000).contains(&width), "--width {width}: use 400 to 6000 px");
    Ok(FigureOptions {
        kinds: FigureKind::parse_list(&a.kind).map_err(|e| anyhow::anyhow!("--kind: {e}"))?,
        times_s: a.times.as_deref().map(parse_times).transpose().map_err(|e| anyhow::anyhow!("--times: {e}"))?,
        vehicle: a.vehicle,
        formats: ImageFormat::parse_list(&a.format).map_err(|e| anyhow::anyhow!("--format: {e}"))?,
        width_px: width,
    })
}

/// `silentrun plot`.
pub fn plot(a: &PlotArgs) -> Result<()> {
    run(&a.dir, &options(a)?, a.replay)
}

/// Prints the files written (`list`) or only their count, as they will be in
/// `shown` (the folder written may be its staging folder).
fn report(dir: &Path, shown: &Path, paths: &[std::path::PathBuf], started: Instant, list: bool) {
    let shown_dir = shown.join(FIGURES_DIR);
    if list {
        for p in paths {
            let name = p.strip_prefix(dir).unwrap_or(p);
            println!("  wrote {}", shown_dir.join(name).display());
        }
    }
    println!("  {} figures in {} ({:.1} s)", paths.len(), shown_dir.display(), started.elapsed().as_secs_f64());
}

/// Draws the figures of a run in memory into `out/figures/` (`out` becomes
/// `shown`); `list` prints every file.
pub fn after_run(out: &Path, shown: &Path, run: &RunOutput, opts: &FigureOptions, list: bool) -> Result<()> {
    let started = Instant::now();
    let figures = render_run(run, opts)?;
    let dir = out.join(FIGURES_DIR);
    let paths = write_figures(&dir, &figures)?;
    report(&dir, shown, &paths, started, list);
    Ok(())
}

/// Draws the compare figure of the folder `out` (just written; it becomes
/// `shown`) into `out/figures/`.
pub fn after_compare(out: &Path, shown: &Path, opts: &FigureOptions) -> Result<()> {
    let started = Instant::now();
    let compare = CompareOutput::load(out)?;
    let figures = render_compare(&compare, opts)?;
    let dir = out.join(FIGURES_DIR);
    let paths = write_figures(&dir, &figures)?;
    report(&dir, shown, &paths, started, false);
    Ok(())
}

/// `silentrun plot DIR`: redraws the figures of a run or compare folder from its files alone
/// (and, with `replay`, a run folder's replay.html).
pub fn run(dir: &Path, opts: &FigureOptions, replay: bool) -> Result<()> {
    let started = Instant::now();
    anyhow::ensure!(
        dir.is_dir(),
        "{}: no such folder (give the --out folder of `silentrun run` or `silentrun compare`)",
        dir.display()
    );
    let is_compare = dir.join("compare.json").is_file();
    let run_kinds: Vec<FigureKind> = opts.kinds.iter().copied().filter(|k| *k != FigureKind::Compare).collect();
    let all = FigureKind::ALL.iter().all(|k| opts.kinds.contains(k));
    let figures = if is_compare {
        if !all && !run_kinds.is_empty() {
            bail!(
                "{} is a compare folder, whose figure is `compare`; the {} figures need a run folder \
                 (`silentrun run DIR/scenarios/run-000.resolved.toml --out RUN --plots`)",
                dir.display(),
                run_kinds.iter().map(|k| k.name()).collect::<Vec<_>>().join(", ")
            );
        }
        anyhow::ensure!(
            !replay,
            "{} is a compare folder; --replay redraws a run folder's replay (e.g. {}/runs/potential-field)",
            dir.display(),
            dir.display()
        );
        let compare = CompareOutput::load(dir)?;
        render_compare(&compare, opts)?
    } else {
        if !all && run_kinds.is_empty() {
            let missing = dir.join("compare.json");
            bail!(
                "{}: no such file: `--kind compare` needs the --out folder of `silentrun compare`",
                missing.display()
            );
        }
        let run = RunOutput::load(dir).with_context(|| format!("cannot read the run folder {}", dir.display()))?;
        println!(
            "silentrun plot: run folder {} ({}, {} vehicles)",
            dir.display(),
            run.metrics.strategy,
            run.vehicles().len()
        );
        if replay {
            write_replay(dir, &run)?;
        }
        render_run(&run, opts)?
    };
    let out = dir.join(FIGURES_DIR);
    let paths = write_figures(&out, &figures)?;
    report(&out, dir, &paths, started, true);
    Ok(())
}

/// Writes DIR/replay.html of a run (the rows and metrics as saved) and prints its size.
pub fn write_replay(dir: &Path, run: &RunOutput) -> Result<()> {
    let started = Instant::now();
    let rows = run.rows();
    let m = &run.metrics;
    let outcome = m.outcome();
    let options = silentrun::replay::ReplayOptions {
        title: format!("silentrun: {} on {} (seed {}, run {})", m.strategy, m.scenario, m.seed, m.run),
        ..Default::default()
    };
    let html = silentrun::replay::replay_html(&run.world, &rows, &outcome, &options)?;
    let path = dir.join("replay.html");
    silentrun::output::write_atomic(&path, html.as_bytes())?;
    println!(
        "  replay.html: {:.2} MB ({} bytes), written in {:.0} ms",
        html.len() as f64 / 1e6,
        html.len(),
        started.elapsed().as_secs_f64() * 1000.0
    );
    Ok(())
}
