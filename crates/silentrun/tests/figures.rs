//! Figures drawn from a small run: every kind renders as a non-trivial PNG
//! and SVG, a run folder read back draws the same bytes as the run in
//! memory, and broken folders give errors that name the file.

use silentrun::experiment::OptimalSummary;
use silentrun::figures::{FigureKind, FigureOptions, ImageFormat, render_compare, render_run, snap_times};
use silentrun::output::{CompareOutput, RunOutput};
use silentrun::planner::potential_field::PotentialField;
use silentrun::registry::Registry;
use silentrun::scenario::{ScenarioSpec, resolve_named};
use silentrun::sim::{TrajectoryLog, World, simulate};
use std::collections::HashSet;
use std::path::Path;
use std::sync::Arc;

/// The shared small scenario (tests/fixtures/small.toml).
const SMALL: &str = include_str!("fixtures/small.toml");

struct Run {
    output: RunOutput,
}

fn small_run(toml: &str) -> Run {
    let spec = ScenarioSpec::from_toml_str(toml, "small.toml").unwrap();
    let explicit = resolve_named(&spec, 0, "small.toml").unwrap();
    let world = World::build(&explicit).unwrap();
    let mut log = TrajectoryLog::default();
    let outcome = simulate(&world, &PotentialField, 0, &mut log).unwrap();
    let output =
        RunOutput::from_simulation(world, Arc::new(PotentialField), &log.rows, &outcome, "small.toml", 0).unwrap();
    Run { output }
}

/// Writes the run folder as `silentrun run` does.
fn write_folder(run: &Run, dir: &Path) {
    run.output.write(dir).unwrap();
}

fn decode_png(bytes: &[u8]) -> (u32, u32, Vec<u8>) {
    let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    let mut reader = decoder.read_info().expect("a PNG header");
    let mut buf = vec![0; reader.output_buffer_size().expect("a buffer size")];
    let info = reader.next_frame(&mut buf).expect("PNG data");
    assert_eq!(info.color_type, png::ColorType::Rgb);
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

/// Checks a PNG: its width, a fraction of non-white pixels and a number of distinct colours.
fn check_png(name: &str, bytes: &[u8], width: u32, min_ink: f64, min_colours: usize) {
    let (w, h, rgb) = decode_png(bytes);
    assert_eq!(w, width, "{name}");
    assert!(h >= width / 2 && h <= 2 * width && h % 2 == 0, "{name}: height {h}");
    let pixels = rgb.chunks(3);
    let n = (w * h) as f64;
    let ink = pixels.clone().filter(|p| p != &[255, 255, 255]).count() as f64 / n;
    let colours: HashSet<&[u8]> = pixels.collect();
    assert!(ink >= min_ink, "{name}: only {:.1} % of the pixels are drawn", 100.0 * ink);
    assert!(colours.len() >= min_colours, "{name}: {} colours", colours.len());
}

fn check_svg(name: &str, bytes: &[u8], width: u32) {
    let s = std::str::from_utf8(bytes).expect("UTF-8 SVG");
    assert!(s.starts_with(&format!("<svg width=\"{width}\"")), "{name}");
    assert!(s.matches("<text").count() >= 10, "{name}: axis labels, ticks and titles are <text>");
    assert!(s.contains("<polyline") && (s.contains("<polygon") || s.contains("<rect")), "{name}");
    assert!(s.trim_end().ends_with("</svg>"), "{name}");
}

#[test]
fn every_run_figure_renders_as_png_and_svg_with_content() {
    let run = small_run(SMALL);
    assert!(run.output.metrics.fleet.detections >= 1, "the scenario detects vehicle 1");
    let opts = FigureOptions::default();
    let figures = render_run(&run.output, &opts).unwrap();
    let names: Vec<&str> = figures.iter().map(|f| f.file_name.as_str()).collect();
    // Default times 0.1, 2.5, 4 h clip to the 1 h run: 0.1 h and 1 h; currents and surface at 1 h.
    for expected in [
        "currents_t1.00h",
        "potential_v0_t0.10h",
        "potential_v0_t1.00h",
        "energy_t0.10h",
        "energy_t1.00h",
        "paths",
        "surface_v0_t1.00h",
        "timeseries_energy",
    ] {
        for ext in ["png", "svg"] {
            let n = format!("{expected}.{ext}");
            assert!(names.contains(&n.as_str()), "{n} missing from {names:?}");
        }
    }
    assert_eq!(figures.len(), 16, "{names:?}");
    assert!(!names.iter().any(|n| n.starts_with("timeseries_actuators")), "no telemetry, no actuator figure");
    for f in &figures {
        if f.file_name.ends_with(".png") {
            let map = ["potential", "energy", "currents"].iter().any(|k| f.file_name.starts_with(k));
            let (ink, colours) = if map {
                (0.5, 40)
            } else if f.file_name.starts_with("surface") {
                (0.25, 40)
            } else {
                (0.02, 12)
            };
            check_png(&f.file_name, &f.bytes, 1200, ink, colours);
        } else {
            check_svg(&f.file_name, &f.bytes, 1200);
        }
    }
}

#[test]
fn figures_from_the_saved_folder_equal_those_from_memory() {
    let run = small_run(SMALL);
    let dir = tempfile::tempdir().unwrap();
    write_folder(&run, dir.path());
    let loaded = RunOutput::load(dir.path()).unwrap();
    // The same rows at the file's precision, bit for bit.
    assert_eq!(loaded.records().len(), run.output.records().len());
    for (a, b) in loaded.vehicles().iter().zip(run.output.vehicles()) {
        assert!(a.rows == b.rows);
    }
    // Written again, the folder is the same bytes.
    let again = tempfile::tempdir().unwrap();
    loaded.write(again.path()).unwrap();
    for name in silentrun::output::RUN_FILES {
        let (x, y) = (std::fs::read(dir.path().join(name)).unwrap(), std::fs::read(again.path().join(name)).unwrap());
        assert!(x == y, "{name} differs when a loaded folder is written again");
    }
    assert!(loaded.metrics == run.output.metrics, "metrics.json reads back as written");
    let opts = FigureOptions {
        kinds: vec![FigureKind::Potential, FigureKind::Energy, FigureKind::Paths, FigureKind::Timeseries],
        times_s: Some(vec![1800.0]),
        vehicle: 1,
        formats: vec![ImageFormat::Png, ImageFormat::Svg],
        width_px: 900,
    };
    let a = render_run(&run.output, &opts).unwrap();
    let b = render_run(&loaded, &opts).unwrap();
    assert_eq!(a.len(), 8);
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x.file_name, y.file_name);
        assert!(x.bytes == y.bytes, "{} differs between memory and folder", x.file_name);
    }
    assert!(a.iter().any(|f| f.file_name == "potential_v1_t0.50h.png"));
    check_png("potential at 900 px", &a[0].bytes, 900, 0.4, 40);
    // The vehicle learned of the obstacle on the way: the known obstacles follow the simulator's rule.
    let last = loaded.t_end();
    let known: Vec<usize> = (0..2).flat_map(|j| loaded.known_obstacles_at(j, last).unwrap()).collect();
    assert!(known.contains(&0), "{known:?}");
    assert!(loaded.known_obstacles_at(0, 0.0).unwrap().is_empty());
}

#[test]
fn times_snap_to_the_run_and_a_missing_vehicle_is_an_error() {
    let run = small_run(SMALL);
    assert_eq!(snap_times(&run.output, &[360.4, 9000.0, 14_400.0, 3600.0]), vec![360.0, 3600.0]);
    let opts = FigureOptions { vehicle: 2, ..FigureOptions::default() };
    let err = render_run(&run.output, &opts).unwrap_err().to_string();
    assert!(err.contains("no vehicle 2") && err.contains("0 to 1"), "{err}");
}

#[test]
fn the_compare_figure_renders_with_the_paper_and_the_optimal_bound() {
    let spec = ScenarioSpec::from_toml_str(SMALL, "small.toml").unwrap();
    let report = silentrun::experiment::compare(&spec, "small.toml", 2, &|| {}).unwrap();
    let dir = tempfile::tempdir().unwrap();
    CompareOutput::new(spec.clone(), report.clone(), None).write(dir.path()).unwrap();
    let compare = CompareOutput::load(dir.path()).unwrap();
    assert!(compare.optimal.is_none());
    assert!(compare.report == report, "compare.json and the run scenarios read back as written");
    assert_eq!(compare.report.summary.len(), Registry::builtin().strategies().len());
    let opts = FigureOptions::default();
    let plain = render_compare(&compare, &opts).unwrap();
    assert_eq!(plain.iter().map(|f| f.file_name.as_str()).collect::<Vec<_>>(), ["compare.png", "compare.svg"]);
    check_png("compare", &plain[0].bytes, 1200, 0.05, 12);
    check_svg("compare", &plain[1].bytes, 1200);
    let svg = String::from_utf8(plain[1].bytes.clone()).unwrap();
    assert!(svg.contains("paper, Table I") && svg.contains("potential") && !svg.contains("optimal exposure"));

    let optimal = OptimalSummary {
        h_m: 500.0,
        optimum_e_m: vec![],
        lower_bound_e_m: vec![],
        refined_h_m: 250.0,
        refined: vec![],
        free_end_h_m: 1000.0,
        free_end_e_m: vec![],
        free_end_lower_bound_e_m: vec![],
        optimum_mean_e_m: 800.0,
        strategies: vec![],
    };
    CompareOutput::new(spec.clone(), report, Some(optimal)).write(dir.path()).unwrap();
    let with_optimum = CompareOutput::load(dir.path()).unwrap();
    assert_eq!(with_optimum.optimal.as_ref().unwrap().optimum_mean_e_m, 800.0);
    let figs = render_compare(&with_optimum, &opts).unwrap();
    assert!(
        String::from_utf8(figs[1].bytes.clone())
            .unwrap()
            .contains("optimal exposure of goal-reaching paths (mean, grid 500 m)")
    );
    assert_ne!(figs[0].bytes, plain[0].bytes);

    // A compare folder has no run figures, and a run folder has no compare figure.
    let run = small_run(SMALL);
    let only_compare = FigureOptions { kinds: vec![FigureKind::Compare], ..FigureOptions::default() };
    assert!(render_run(&run.output, &only_compare).unwrap().is_empty());
}

#[test]
fn the_actuator_figure_appears_for_the_remus_model() {
    let toml = SMALL.replace("[currents]", "[vehicles]\n    vehicle = \"remus100\"\n    [currents]");
    let toml = toml.replace("end_s = 3600.0", "end_s = 900.0");
    let run = small_run(&toml);
    assert!(run.output.has_telemetry());
    let opts = FigureOptions { kinds: vec![FigureKind::Timeseries], ..FigureOptions::default() };
    let figures = render_run(&run.output, &opts).unwrap();
    let names: Vec<&str> = figures.iter().map(|f| f.file_name.as_str()).collect();
    assert_eq!(
        names,
        ["timeseries_energy.png", "timeseries_actuators.png", "timeseries_energy.svg", "timeseries_actuators.svg"]
    );
    check_png("actuators", &figures[1].bytes, 1200, 0.04, 12);
    let svg = String::from_utf8(figures[3].bytes.clone()).unwrap();
    assert!(svg.contains("propeller speed (rpm)") && svg.contains("rudder angle"));
}

#[test]
fn a_broken_run_folder_gives_errors_naming_the_file() {
    let run = small_run(SMALL);
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write_folder(&run, d);
    // The files are edited by hand below: list them again in the manifest, so that what is
    // tested is the reader's own check of each file (the manifest alone refuses any edit).
    let reseal = |d: &Path| {
        let files: Vec<String> =
            silentrun::output::RUN_FILES.iter().filter(|f| d.join(f).is_file()).map(|f| f.to_string()).collect();
        silentrun::output::write_manifest(d, "run", &files).unwrap();
    };
    let load_err = |d: &Path| {
        reseal(d);
        RunOutput::load(d).unwrap_err().to_string()
    };

    let csv = std::fs::read_to_string(d.join("trajectories.csv")).unwrap();
    let mut lines: Vec<String> = csv.lines().map(String::from).collect();

    // A cell that is not a number, with its line and column.
    let mut bad = lines.clone();
    let mut cells: Vec<&str> = bad[5].split(',').collect();
    cells[2] = "east";
    bad[5] = cells.join(",");
    std::fs::write(d.join("trajectories.csv"), bad.join("\n")).unwrap();
    let e = load_err(d);
    assert!(
        e.contains("trajectories.csv") && e.contains("line 6") && e.contains("x_m") && e.contains("not a number"),
        "{e}"
    );

    // A wrong header.
    lines[0] = lines[0].replace("x_m", "east_m");
    std::fs::write(d.join("trajectories.csv"), lines.join("\n")).unwrap();
    let e = load_err(d);
    assert!(e.contains("trajectories.csv") && e.contains("line 1") && e.contains("header"), "{e}");

    // A missing file.
    std::fs::remove_file(d.join("trajectories.csv")).unwrap();
    let e = load_err(d);
    assert!(e.contains("trajectories.csv") && e.contains("output folder"), "{e}");

    // Sensors of another run.
    write_folder(&run, d);
    let sensors = std::fs::read_to_string(d.join("sensors.csv")).unwrap().replacen("12000.000", "12500.000", 1);
    std::fs::write(d.join("sensors.csv"), sensors).unwrap();
    let e = load_err(d);
    assert!(e.contains("sensors.csv") && e.contains("different runs"), "{e}");

    // metrics.json that is not one.
    write_folder(&run, d);
    std::fs::write(d.join("metrics.json"), "{\"fleet\": 3}").unwrap();
    let e = load_err(d);
    assert!(e.contains("metrics.json") && e.contains("not a run's metrics.json"), "{e}");

    // Rows that are not what the scenario gives: the potential map, drawn from a re-run, refuses them.
    write_folder(&run, d);
    let csv = std::fs::read_to_string(d.join("trajectories.csv")).unwrap();
    let mut lines: Vec<String> = csv.lines().map(String::from).collect();
    let mut cells: Vec<String> = lines[1].split(',').map(String::from).collect();
    assert_eq!((cells[0].as_str(), cells[1].as_str()), ("0", "0"), "row 1 is vehicle 0 at t0");
    cells[2] = format!("{:.3}", cells[2].parse::<f64>().unwrap() + 25.0);
    lines[1] = cells.join(",");
    std::fs::write(d.join("trajectories.csv"), lines.join("\n") + "\n").unwrap();
    reseal(d);
    let edited = RunOutput::load(d).unwrap();
    let opts =
        FigureOptions { kinds: vec![FigureKind::Potential], times_s: Some(vec![0.0]), ..FigureOptions::default() };
    let e = render_run(&edited, &opts).unwrap_err().to_string();
    assert!(e.contains("trajectories.csv") && e.contains("not what the scenario gives"), "{e}");

    // An empty folder has no manifest: it is not a complete folder of either kind.
    let empty = tempfile::tempdir().unwrap();
    let e = RunOutput::load(empty.path()).unwrap_err().to_string();
    assert!(e.contains("no manifest.json") && e.contains("silentrun run"), "{e}");
    let e = CompareOutput::load(empty.path()).unwrap_err().to_string();
    assert!(e.contains("no manifest.json") && e.contains("silentrun compare"), "{e}");
    // A file the manifest lists but the folder lacks.
    write_folder(&run, d);
    std::fs::remove_file(d.join("obstacles.csv")).unwrap();
    let e = RunOutput::load(d).unwrap_err().to_string();
    assert!(e.contains("obstacles.csv is missing"), "{e}");
}
