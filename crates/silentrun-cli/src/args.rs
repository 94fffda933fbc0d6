//! The command line: every command, its options and their help.

use clap::{Args, Parser, Subcommand};
use silentrun::optimal::breach::Side;
use silentrun::registry::Registry;
use std::path::PathBuf;

#[derive(Parser)]
#[command(
    name = "silentrun",
    version,
    about = "Minimum-exposure paths for vehicle fleets crossing mobile sensor networks"
)]
#[command(
    after_help = "Examples:\n  silentrun compare                 # Table I on the built-in default scenario\n  silentrun run --out out/run       # one simulation, CSV and JSON outputs\n  silentrun scenario --out my.toml  # write the default scenario to edit"
)]
pub struct Cli {
    /// No progress bars or progress lines (results and errors are still printed).
    #[arg(long, global = true)]
    pub quiet: bool,
    /// Prepare the currents afresh instead of reading (and keeping) them in the cache: the
    /// resampled grid or fitted network of the same data, settings, region, time window and
    /// version, in $SILENTRUN_CACHE_DIR, else $XDG_CACHE_HOME/silentrun, else
    /// $HOME/.cache/silentrun (SILENTRUN_NO_CACHE=1 does the same for every command).
    /// Results are the same bytes either way.
    #[arg(long, global = true)]
    pub no_cache: bool,
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand)]
pub enum Command {
    /// Simulate one scenario with one strategy and write trajectories and metrics.
    #[command(after_help = "Example:\n  silentrun run my.toml --strategy minimum-energy --seed 7 --out out/me\n\n\
        Writes DIR/trajectories.csv, sensors.csv, obstacles.csv, metrics.json and scenario.resolved.toml\n\
        (and DIR/replay.html with --replay).")]
    Run(RunArgs),
    /// The Table I experiment: R random scenarios × every strategy, mean ± std.
    #[command(after_help = "Example:\n  silentrun compare --runs 20 --seed 1 --jobs 2 --out out/compare\n\n\
        Results do not depend on --jobs. Writes DIR/compare.json, compare.md, scenario.toml and\n\
        scenarios/run-NNN.resolved.toml (the explicit scenario of each run; `silentrun run` reruns it).")]
    Compare(CompareArgs),
    /// Join the shard folders of `compare --shard I/N` into the folder one whole compare writes.
    #[command(
        after_help = "Example:\n  silentrun compare --runs 20 --seed 1 --shard 1/2 --out shard-1   # on one machine\n  \
        silentrun compare --runs 20 --seed 1 --shard 2/2 --out shard-2   # on another\n  \
        silentrun merge shard-1 shard-2 --out out/compare\n\n\
        The merged folder has the same bytes as `silentrun compare --runs 20 --seed 1 --out out/compare`.\n\
        Nothing is simulated again; a shard missing, given twice or of another compare is refused."
    )]
    Merge(MergeArgs),
    /// A weight sweep: the compare at every point of a grid of scenario parameters, and the Pareto front.
    #[command(
        after_help = "Example:\n  silentrun sweep --set planner.w_exposure=100,300,1000 --set planner.goal_gain=log:0.25:1:3 --runs 10\n\n\
        Every point runs the same draws (unless a swept parameter changes them). Writes DIR/sweep.csv, sweep.json,\n\
        figures/sweep.png and sweep.svg (exposure against power of the first strategy, Pareto front among the points\n\
        whose vehicles arrive 95 % of the time)."
    )]
    Sweep(SweepArgs),
    /// Each vehicle's globally optimal minimum-exposure path beside every strategy's exposure.
    #[command(
        after_help = "Example:\n  silentrun optimal --seed 1 --out out/optimal\n\n        Writes DIR/optimal.json and optimal_paths.csv (vehicle, t_s, x_m, y_m)."
    )]
    Optimal(OptimalArgs),
    /// The network's worst-case coverage: least-exposure crossing and maximal breach path.
    #[command(
        after_help = "Example:\n  silentrun breach --from west --to east --at 7200 --out out/breach\n\n        Writes DIR/breach.json and breach_paths.csv (path, x_m, y_m)."
    )]
    Breach(BreachArgs),
    /// Draw publication figures (PNG, SVG) from a `run` or `compare` output folder alone.
    #[command(after_help = "Examples:\n  silentrun plot out/run                       # every figure of a run\n  \
        silentrun plot out/run --kind potential,energy --times 0.5h,3h --vehicle 2\n  \
        silentrun plot out/compare                   # the Table I comparison\n\n\
        Kinds: currents (Fig. 1), potential (Fig. 2), energy (Fig. 3a-c), paths (Fig. 3d), surface (Fig. 4),\n\
        timeseries, compare (from a compare folder), or all. Without --times, potential and energy are drawn\n\
        at 0.1, 2.5 and 4 h, currents and surface at 4 h (clipped to the run). Writes DIR/figures/.")]
    Plot(PlotArgs),
    /// Write the built-in default scenario as commented TOML, to edit.
    #[command(after_help = "Example:\n  silentrun scenario --out my.toml && silentrun run my.toml")]
    Scenario {
        /// Target file (standard output when omitted). An existing file is kept unless --force.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Replace an existing file.
        #[arg(long)]
        force: bool,
    },
    /// Real ocean currents: inspect data files, fit the paper's network, sample a source.
    Currents {
        #[command(subcommand)]
        command: crate::currents_cmd::CurrentsCommand,
    },
    /// Standard manoeuvres of the REMUS 100 model: speed law, turning circle, step response, currents.
    #[command(after_help = "Example:\n  silentrun vehicle --rpm 1500 --rudder 10")]
    Vehicle(crate::vehicle_cmd::Manoeuvres),
    /// Time the default `compare` (vehicle-steps per second) and the current models.
    #[command(after_help = "Example:\n  silentrun bench --runs 5 --repeat 5\n  silentrun bench --suite currents")]
    Bench(BenchArgs),
    /// The JSON Schemas of every JSON output (metrics, compare, optimal, breach, sweep, models, …).
    #[command(
        after_help = "Examples:\n  silentrun schema                    # list them\n  silentrun schema compare            # print one\n  silentrun schema --out schemas      # write NAME.schema.json for each"
    )]
    Schema {
        /// The schema to print (all with --out).
        name: Option<String>,
        /// Write NAME.schema.json files into this folder.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Replace schema files that differ.
        #[arg(long)]
        force: bool,
    },
    /// Shell completions (bash, zsh, fish, elvish, powershell), printed to standard output.
    #[command(
        after_help = "Examples:\n  silentrun completions bash > ~/.local/share/bash-completion/completions/silentrun\n  silentrun completions zsh > ~/.zfunc/_silentrun\n  silentrun completions fish > ~/.config/fish/completions/silentrun.fish"
    )]
    Completions {
        /// The shell to complete for.
        shell: clap_complete::Shell,
    },
    /// Manual pages (roff): silentrun(1) to standard output, or one page per command into a folder.
    #[command(
        after_help = "Examples:\n  silentrun man | man -l -\n  silentrun man --out ~/.local/share/man/man1   # then: man silentrun-compare"
    )]
    Man {
        /// Write silentrun.1 and silentrun-COMMAND.1 for every command into this folder.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Replace existing pages.
        #[arg(long)]
        force: bool,
    },
}

/// A registered strategy's name (the error lists them).
fn strategy_name(s: &str) -> Result<String, String> {
    Registry::builtin()
        .strategy(s, "--strategy")
        .map(|_| s.to_string())
        .map_err(|e| format!("{}; {}", e.problem, e.fix))
}

/// A registered vehicle model's name (the error lists them).
fn vehicle_name(s: &str) -> Result<String, String> {
    Registry::builtin()
        .vehicle_model(s, "--vehicle")
        .map(|_| s.to_string())
        .map_err(|e| format!("{}; {}", e.problem, e.fix))
}

/// What `run` and `compare` may override in a scenario.
#[derive(Args, Clone)]
pub struct Overrides {
    /// Scenario file (TOML); the built-in default when omitted.
    pub scenario: Option<PathBuf>,
    /// Vehicle model: kinematic or remus100 (default: the scenario's).
    #[arg(long, value_parser = vehicle_name)]
    pub vehicle: Option<String>,
    /// Seed of every random draw (default: the scenario's).
    #[arg(long)]
    pub seed: Option<u64>,
    /// The potential field as the paper publishes it: every addition in [planner.potential_field]
    /// switched off and random-walk escapes (see what the paper's terms alone do).
    #[arg(long)]
    pub paper_terms: bool,
}

#[derive(Args)]
pub struct RunArgs {
    #[command(flatten)]
    pub scenario: Overrides,
    /// Strategy: potential-field, minimum-energy, obstacle-avoidance or guided (default: the scenario's).
    #[arg(long, value_parser = strategy_name)]
    pub strategy: Option<String>,
    /// Output folder, written whole: refused if it exists and is not empty (see --force).
    #[arg(long, default_value = "out/run")]
    pub out: PathBuf,
    /// Replace an existing, non-empty output folder whole (nothing of the old one is kept).
    #[arg(long)]
    pub force: bool,
    /// Index of the random streams (scenario draws, noise, escapes); `compare` uses 0..R-1,
    /// so `--run-index 3` on compare's scenarios/run-003.resolved.toml replays its run 3.
    #[arg(long, default_value_t = 0)]
    pub run_index: u64,
    /// Also write DIR/replay.html: an interactive, self-contained replay of the run (open it in a browser).
    #[arg(long)]
    pub replay: bool,
    /// Also draw every figure (PNG and SVG) into DIR/figures/, as `silentrun plot DIR` would.
    #[arg(long)]
    pub plots: bool,
}

#[derive(Args)]
pub struct CompareArgs {
    #[command(flatten)]
    pub scenario: Overrides,
    /// Number of random scenarios R (the paper: 5).
    #[arg(long, default_value_t = 5)]
    pub runs: usize,
    /// Also compute each vehicle's optimal path and every strategy's gap to it.
    #[arg(long)]
    pub optimal: bool,
    /// Strategies to compare, comma-separated (default: all, Table I's three then guided).
    #[arg(long, value_delimiter = ',', value_parser = strategy_name)]
    pub strategies: Vec<String>,
    /// Also write run 0 of every strategy as a full run folder DIR/runs/STRATEGY/ with its replay.html.
    #[arg(long)]
    pub replay: bool,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Output folder, written whole: refused if it exists and is not empty (see --force).
    #[arg(long, default_value = "out/compare")]
    pub out: PathBuf,
    /// Replace an existing, non-empty output folder whole (nothing of the old one is kept).
    #[arg(long)]
    pub force: bool,
    /// Finish a compare that was interrupted (killed, out of power): the simulations it finished
    /// are kept beside DIR and not run again; the result is the same as an uninterrupted compare.
    #[arg(long)]
    pub resume: bool,
    /// Also draw the comparison figure (PNG and SVG) into DIR/figures/, and run 0 of every
    /// strategy as a run folder DIR/runs/STRATEGY/ with all its figures.
    #[arg(long)]
    pub plots: bool,
    /// Compute only shard I of N, numbered 1 to N (runs r with r mod N = I − 1, and their optimal references) into
    /// --out, a shard folder for `silentrun merge`; shards run anywhere, in any order.
    #[arg(long, value_name = "I/N", value_parser = silentrun::experiment::Shard::parse, conflicts_with_all = ["plots", "replay"])]
    pub shard: Option<silentrun::experiment::Shard>,
}

#[derive(Args)]
pub struct MergeArgs {
    /// The shard folders of one compare (`compare … --shard I/N`), every I once.
    #[arg(required = true)]
    pub shards: Vec<PathBuf>,
    /// Output folder, written whole: refused if it exists and is not empty (see --force).
    #[arg(long, default_value = "out/compare")]
    pub out: PathBuf,
    /// Replace an existing, non-empty output folder whole.
    #[arg(long)]
    pub force: bool,
    /// As `compare --plots`.
    #[arg(long)]
    pub plots: bool,
    /// As `compare --replay`.
    #[arg(long)]
    pub replay: bool,
    /// Worker threads for --plots/--replay (default: all cores).
    #[arg(long)]
    pub jobs: Option<usize>,
}

#[derive(Args)]
pub struct SweepArgs {
    #[command(flatten)]
    pub scenario: Overrides,
    /// A swept parameter: PATH=V1,V2,... or PATH=log:LO:HI:N or PATH=lin:LO:HI:N (repeat for a grid).
    #[arg(long = "set", required = true, value_parser = silentrun::experiment::SweepAxis::parse)]
    pub axes: Vec<silentrun::experiment::SweepAxis>,
    /// Random scenarios per point.
    #[arg(long, default_value_t = 10)]
    pub runs: usize,
    /// Strategies at each point, comma-separated; the first one's front is drawn (default: potential-field,minimum-energy).
    #[arg(long, value_delimiter = ',', value_parser = strategy_name)]
    pub strategies: Vec<String>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Output folder, written whole: refused if it exists and is not empty (see --force).
    #[arg(long, default_value = "out/sweep")]
    pub out: std::path::PathBuf,
    /// Replace an existing, non-empty output folder whole (nothing of the old one is kept).
    #[arg(long)]
    pub force: bool,
}

#[derive(Args)]
pub struct OptimalArgs {
    /// Scenario file (TOML); the built-in default when omitted.
    pub scenario: Option<PathBuf>,
    /// Only this vehicle.
    #[arg(long)]
    pub vehicle: Option<usize>,
    /// Seed of every random draw (default: the scenario's).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Index of the random streams (a compare run).
    #[arg(long, default_value_t = 0)]
    pub run_index: u64,
    /// Grid spacing of the space-time solver, m.
    #[arg(long, default_value_t = 500.0)]
    pub resolution_m: f64,
    /// Local refinement sweeps of the optimal path on the continuous field.
    #[arg(long, default_value_t = 5)]
    pub refine: usize,
    /// Output folder, written whole: refused if it exists and is not empty (see --force).
    #[arg(long, default_value = "out/optimal")]
    pub out: PathBuf,
    /// Replace an existing, non-empty output folder whole (nothing of the old one is kept).
    #[arg(long)]
    pub force: bool,
}

#[derive(Args)]
pub struct BreachArgs {
    /// Scenario file (TOML); the built-in default when omitted.
    pub scenario: Option<PathBuf>,
    /// Side the crossing starts from: west, east, south or north.
    #[arg(long, default_value = "west")]
    pub from: Side,
    /// Opposite side it must reach.
    #[arg(long, default_value = "east")]
    pub to: Side,
    /// Time of the sensor positions, s (default t0).
    #[arg(long)]
    pub at: Option<f64>,
    /// Seed of every random draw (default: the scenario's).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Grid spacing, m.
    #[arg(long, default_value_t = 250.0)]
    pub resolution_m: f64,
    /// Output folder, written whole: refused if it exists and is not empty (see --force).
    #[arg(long, default_value = "out/breach")]
    pub out: PathBuf,
    /// Replace an existing, non-empty output folder whole (nothing of the old one is kept).
    #[arg(long)]
    pub force: bool,
}

#[derive(Args)]
pub struct PlotArgs {
    /// The --out folder of `silentrun run` or `silentrun compare`.
    pub dir: PathBuf,
    /// Figure kinds, comma-separated: currents, potential, energy, paths, surface, timeseries, compare or all.
    #[arg(long, default_value = "all")]
    pub kind: String,
    /// Times of the time-dependent figures, comma-separated: 2.5h, 30min, 900s or seconds.
    #[arg(long)]
    pub times: Option<String>,
    /// The vehicle whose potential U is drawn.
    #[arg(long, default_value_t = 0)]
    pub vehicle: usize,
    /// Image formats, comma-separated: png, svg.
    #[arg(long, default_value = "png,svg")]
    pub format: String,
    /// Image width, px (text is sized for 1200).
    #[arg(long, default_value_t = 1200)]
    pub width: u32,
    /// Also rewrite DIR/replay.html from a run folder's files.
    #[arg(long)]
    pub replay: bool,
}

#[derive(Args)]
pub struct BenchArgs {
    /// What to time: compare, remus (compare with REMUS 100 vehicles), references (the
    /// optimal references of `compare --optimal`), currents, eikonal, scale (planner steps
    /// per second over a grid of network and fleet sizes) or all (every suite but
    /// references and scale).
    #[arg(long, default_value = "all")]
    pub suite: String,
    /// scale: network sizes, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "1000,10000,100000,1000000")]
    pub sensors: Vec<usize>,
    /// scale: fleet sizes, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "10,100,1000,10000")]
    pub vehicles: Vec<usize>,
    /// scale: planner steps per point (the first, with the launch, is not timed).
    #[arg(long, default_value_t = 4)]
    pub steps: usize,
    /// scale: detection.energy_tolerance (energy units, θ = 1; 0 sums every sensor).
    #[arg(long, default_value_t = 1e-3)]
    pub tolerance: f64,
    /// scale: the grid without its largest corners (sensors ≤ 10⁵, vehicles ≤ 10³).
    #[arg(long)]
    pub quick: bool,
    /// scale: also write the results as JSON to this file.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Runs per compare.
    #[arg(long, default_value_t = 5)]
    pub runs: usize,
    /// How many times to time it.
    #[arg(long, default_value_t = 3)]
    pub repeat: usize,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub jobs: Option<usize>,
}
