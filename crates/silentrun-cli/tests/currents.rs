//! `silentrun currents …` and scenarios on real data, as a user runs them.

use std::path::{Path, PathBuf};
use std::process::Command;

fn silentrun(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_silentrun")).args(args).output().expect("the binary runs");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn data(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data").join(rel)
}

const TOTALS: &str = "codar/totals/hfr_rtv_midatl_6km_oi_maracoos_2022_02_21_1200.nc";

#[test]
fn info_describes_grids_and_radials() {
    let nc = data(TOTALS);
    let (ok, out, err) = silentrun(&["currents", "info", nc.to_str().unwrap()]);
    assert!(ok, "{err}");
    assert!(out.contains("196 lon × 187 lat = 36652 cells"), "{out}");
    assert!(out.contains("finite u, v cells: 5336"), "{out}");
    assert!(out.contains("24 lon × 17 lat cells"), "{out}");
    let ruv = data("codar/radials/SEAB/RDLi_SEAB_2019_01_01_0000.ruv");
    let (ok, out, err) = silentrun(&["currents", "info", ruv.to_str().unwrap()]);
    assert!(ok, "{err}");
    assert!(out.contains("LLUV RDL9 — 745 rows") && out.contains("2019-01-01T00:00:00Z"), "{out}");
}

#[test]
fn sample_reads_a_grid_cell() {
    let nc = data(TOTALS);
    let (ok, out, err) =
        silentrun(&["currents", "sample", nc.to_str().unwrap(), "--at", "-73.376114,39.0507,2022-02-21T12:00:00Z"]);
    assert!(ok, "{err}");
    assert!(out.contains("u = -0.1200 m/s, v = 0.0400 m/s"), "{out}");
    let (ok, _, err) = silentrun(&["currents", "sample", nc.to_str().unwrap(), "--at", "-75.5,40.5,0"]);
    assert!(!ok && err.contains("no data"), "{err}");
}

#[test]
fn fit_radials_with_held_out_hours_then_run_a_scenario_on_the_model() {
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("seab.json");
    let files: Vec<String> = (0..8)
        .map(|h| data(&format!("codar/radials/SEAB/RDLi_SEAB_2019_01_01_{h:02}00.ruv")).display().to_string())
        .collect();
    let mut args: Vec<&str> = vec!["currents", "fit"];
    args.extend(files.iter().map(String::as_str));
    args.extend(["--hidden", "6", "--holdout-every", "4", "--out", model.to_str().unwrap()]);
    let (ok, out, err) = silentrun(&args);
    assert!(ok, "{err}");
    for needle in ["γ =", "training RMSE", "held-out RMSE (network)", "held-out RMSE (time interpolation)"] {
        assert!(out.contains(needle), "`{needle}` missing:\n{out}");
    }
    let json: serde_json::Value = serde_json::from_slice(&std::fs::read(&model).unwrap()).unwrap();
    assert_eq!(json["format"], "silentrun-current-network/1");
    assert_eq!(json["network"]["n_hidden"], 6);

    // Sampling the model gives a current of plausible size near Sea Bright.
    let (ok, out, err) =
        silentrun(&["currents", "sample", model.to_str().unwrap(), "--at", "-73.9,40.3,2019-01-01T02:00:00Z"]);
    assert!(ok, "{err}");
    assert!(out.contains("network (6 hidden units)"), "{out}");

    // A scenario off Sea Bright on that model.
    let scenario = dir.path().join("seab.toml");
    let text = silentrun::scenario::DEFAULT_SCENARIO_TOML
        .replace("centre_lat_deg = 39.05", "centre_lat_deg = 40.25")
        .replace("centre_lon_deg = -73.4", "centre_lon_deg = -73.75")
        .replace("width_km = 90.0", "width_km = 30.0")
        .replace("height_km = 82.51", "height_km = 30.0")
        .replace("end_s = 21600.0", "end_s = 3600.0")
        .replace("goal_distance_km = [30.0, 34.5]", "goal_distance_km = [5.0, 6.0]")
        .replace("count = 12", "count = 3")
        .replace("count = 3\nsize_km = 4.0", "count = 1\nsize_km = 2.0")
        .replace("count = 5\ngoal_distance_km", "count = 2\ngoal_distance_km")
        .replace(
            "paths = [\"builtin:hfr_rtv_midatl_6km_oi_maracoos_2022_02_21_1200.nc\"]",
            "paths = []\nnetwork_file = \"seab.json\"\nstart_time = \"2019-01-01T01:00:00Z\"",
        );
    std::fs::write(&scenario, text).unwrap();
    let out_dir = dir.path().join("run");
    let (ok, out, err) = silentrun(&["run", scenario.to_str().unwrap(), "--out", out_dir.to_str().unwrap()]);
    assert!(ok, "{err}\n{out}");
    let traj = std::fs::read_to_string(out_dir.join("trajectories.csv")).unwrap();
    let row: Vec<&str> = traj.lines().nth(1).unwrap().split(',').collect();
    let (cu, cv): (f64, f64) = (row[8].parse().unwrap(), row[9].parse().unwrap());
    assert!(cu.hypot(cv) > 0.0 && cu.hypot(cv) < 1.5, "current {cu}, {cv}");
}

#[test]
fn default_run_on_real_data_reports_its_currents() {
    let dir = tempfile::tempdir().unwrap();
    let (ok, out, err) = silentrun(&["run", "--out", dir.path().to_str().unwrap()]);
    assert!(ok, "{err}");
    assert!(out.contains("currents: network with 10 hidden units fitted by trainbr"), "{out}");
}
