//! `silentrun currents …` and scenarios on real data, as a user runs them.

use std::path::{Path, PathBuf};
use std::process::Command;

fn silentrun(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_silentrun"))
        .env("SILENTRUN_CACHE_DIR", concat!(env!("CARGO_TARGET_TMPDIR"), "/silentrun-cache"))
        .args(args)
        .output()
        .expect("the binary runs");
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
    for needle in ["γ =", "log evidence", "training RMSE", "held-out RMSE (network", "interpolation in time:"] {
        assert!(out.contains(needle), "`{needle}` missing:\n{out}");
    }
    let json: serde_json::Value = serde_json::from_slice(&std::fs::read(&model).unwrap()).unwrap();
    assert_eq!(json["format"], "silentrun-current-network/1");
    assert_eq!(json["network"]["n_hidden"], 6);
    // The model is not replaced unless asked, and the refusal comes before the fit.
    let (ok, _, err) = silentrun(&args);
    assert!(!ok && err.contains("the file exists") && err.contains("--force"), "{err}");
    args.push("--force");
    let (ok, _, err) = silentrun(&args);
    assert!(ok, "{err}");
    assert_eq!(serde_json::from_slice::<serde_json::Value>(&std::fs::read(&model).unwrap()).unwrap(), json);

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
        .replace("contested_fraction = 0.6", "contested_fraction = 0.0")
        .replace("quiet_start_s = 3600.0", "quiet_start_s = 0.0")
        .replace("count = 12", "count = 3")
        .replace("count = 3\nsize_km = 4.0", "count = 1\nsize_km = 2.0")
        .replace("count = 5\ngoal_distance_km", "count = 2\ngoal_distance_km")
        .replace(
            "paths = [\"builtin:maracoos-2019-01-01\"]\nstart_time = \"2019-01-01T06:00:00Z\"\nmodel = \"grid\"",
            "paths = []\nnetwork_file = \"seab.json\"\nstart_time = \"2019-01-01T01:00:00Z\"\nmodel = \"network\"",
        );
    assert!(text.contains("network_file = \"seab.json\""), "the scenario names the fitted model");
    std::fs::write(&scenario, text).unwrap();
    let out_dir = dir.path().join("run");
    let (ok, out, err) = silentrun(&["run", scenario.to_str().unwrap(), "--out", out_dir.to_str().unwrap()]);
    assert!(ok, "{err}\n{out}");
    let traj = std::fs::read_to_string(out_dir.join("trajectories.csv")).unwrap();
    let header: Vec<&str> = traj.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let row: Vec<&str> = traj.lines().nth(1).unwrap().split(',').collect();
    let (cu, cv): (f64, f64) = (row[col("current_u_mps")].parse().unwrap(), row[col("current_v_mps")].parse().unwrap());
    assert!(cu.hypot(cv) > 0.0 && cu.hypot(cv) < 1.5, "current {cu}, {cv}");
}

#[test]
fn default_run_on_real_data_reports_its_currents() {
    let dir = tempfile::tempdir().unwrap();
    let (ok, out, err) = silentrun(&["run", "--out", dir.path().to_str().unwrap()]);
    assert!(ok, "{err}");
    assert!(
        out.contains("currents: grid from builtin:RU_MARA_20190101T000000Z.nc") && out.contains("% of S covered"),
        "{out}"
    );
}

#[path = "../../silentrun/src/currents/test_cdf1.rs"]
mod cdf1;

/// Runs the binary on hostile input: it must fail cleanly (no panic, no
/// abort) with a message naming every one of `needles`.
fn refused(args: &[&str], needles: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_silentrun"))
        .env("SILENTRUN_CACHE_DIR", concat!(env!("CARGO_TARGET_TMPDIR"), "/silentrun-cache"))
        .args(args)
        .output()
        .expect("the binary runs");
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(if err.starts_with("error: invalid value") { 2 } else { 1 }), "{args:?}: {err}");
    assert!(!err.contains("panicked") && !err.contains("Some("), "{err}");
    for n in needles {
        assert!(err.contains(n), "`{n}` missing from: {err}");
    }
    err
}

#[test]
fn hostile_netcdf_files_are_refused_naming_file_and_variable() {
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, bytes: Vec<u8>| {
        let p = dir.path().join(name);
        std::fs::write(&p, bytes).unwrap();
        p.display().to_string()
    };
    let (lat, lon) = ([39.0, 39.1], [-73.2, -73.1]);
    let f = write("no_time.nc", cdf1::totals(&[], &lat, &lon, None, None));
    refused(&["currents", "info", &f], &["no_time.nc", "`time`", "length 0"]);
    refused(&["currents", "sample", &f, "--at", "-73.15,39.05,0"], &["no_time.nc", "`time`"]);
    let f = write("no_lat.nc", cdf1::totals(&[0.0], &[], &lon, None, None));
    refused(&["currents", "info", &f], &["no_lat.nc", "`lat`", "length 0"]);
    let f = write("no_lon.nc", cdf1::totals(&[0.0], &lat, &[], None, None));
    let out = dir.path().join("m.json");
    refused(&["currents", "fit", &f, "--out", out.to_str().unwrap()], &["no_lon.nc", "`lon`", "length 0"]);
    let f = write("fast.nc", cdf1::totals(&[0.0], &lat, &lon, Some(vec![0.1, 0.2, 1e30, 0.1]), None));
    refused(&["currents", "info", &f], &["fast.nc", "variable `u`", "1e30 m/s", "at most 10 m/s"]);
    let f = write("rep.nc", cdf1::totals(&[0.0, 0.0], &lat, &lon, None, None));
    refused(&["currents", "info", &f], &["rep.nc", "time variable `time` repeats"]);
    // Descending time: read, sorted and said so.
    let f = write("desc.nc", cdf1::totals(&[3600.0, 0.0], &lat, &lon, None, None));
    let (ok, out, err) = silentrun(&["currents", "info", &f]);
    assert!(ok, "{err}");
    assert!(
        out.contains("out of time order; they are sorted")
            && out.contains("from 1970-01-01T00:00:00Z to 1970-01-01T01:00:00Z"),
        "{out}"
    );
}

#[test]
fn hostile_fit_options_and_samples_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("m.json");
    let out = out.to_str().unwrap();
    let nc = data(TOTALS).display().to_string();
    // Absurd sizes: refused before anything is allocated, with the estimate and the limit.
    refused(
        &["currents", "fit", &nc, "--hidden", "100000", "--out", out],
        &["--hidden", "1 to 500", "TiB", "limit is 4.0 GiB"],
    );
    refused(&["currents", "fit", &nc, "--hidden", "0", "--out", out], &["--hidden", "1 to 500"]);
    refused(
        &["currents", "fit", &nc, "--holdout-every", "0", "--out", out],
        &["--holdout-every", "valid range 2 or more"],
    );
    refused(
        &["currents", "fit", &nc, "--holdout-every", "1", "--out", out],
        &["--holdout-every", "valid range 2 or more"],
    );
    let csv = |name: &str, text: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p.display().to_string()
    };
    let head = "lon_deg,lat_deg,time,u_mps,v_mps\n";
    let one = csv("one.csv", &format!("{head}-73.4,39.0,2022-02-21T12:00:00Z,0.1,-0.2\n"));
    refused(&["currents", "fit", &one, "--out", out], &["one.csv", "1 training samples", "at least 31"]);
    let north = csv(
        "north.csv",
        &format!("{head}-73.4,39.0,2022-02-21T12:00:00Z,0.1,-0.2\n-73.4,95,2022-02-21T12:00:00Z,0.1,-0.2\n"),
    );
    refused(
        &["currents", "fit", &north, "--out", out],
        &["north.csv", "line 3, column lat_deg", "latitude 95", "[-90, 90]"],
    );
    let dup = csv("dup.csv", "lon_deg,lat_deg,time,u_mps,v_mps,lat_deg\n");
    refused(&["currents", "info", &dup], &["dup.csv", "line 1", "column `lat_deg` appears twice"]);
    assert!(!Path::new(out).exists());
}

#[test]
fn hostile_model_files_are_refused_naming_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("seab.json");
    let files: Vec<String> = (0..2)
        .map(|h| data(&format!("codar/radials/SEAB/RDLi_SEAB_2019_01_01_{h:02}00.ruv")).display().to_string())
        .collect();
    let (ok, _, err) = silentrun(&[
        "currents",
        "fit",
        &files[0],
        &files[1],
        "--hidden",
        "2",
        "--epochs",
        "3",
        "--out",
        model.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let mut json: serde_json::Value = serde_json::from_slice(&std::fs::read(&model).unwrap()).unwrap();
    json["origin"]["lat_deg"] = 95.0.into();
    let bad = dir.path().join("north.json");
    std::fs::write(&bad, json.to_string()).unwrap();
    refused(
        &["currents", "sample", bad.to_str().unwrap(), "--at", "-73.9,40.3,0"],
        &["north.json", "field `origin`", "latitude 95"],
    );
    refused(&["currents", "sample", model.to_str().unwrap(), "--at", "-73.9,95,0"], &["--at", "latitude 95"]);
    // Radial files print their origin as a place, not as debug output.
    let (ok, out, err) = silentrun(&["currents", "info", &files[0]]);
    assert!(ok && out.contains("origin 40.3668167 N, -73.9735333 E") && !out.contains("Some("), "{out}{err}");
}

#[test]
fn fit_error_space_initial_weights_and_epoch_records() {
    let dir = tempfile::tempdir().unwrap();
    let files: Vec<String> = (0..2)
        .map(|h| data(&format!("codar/radials/SEAB/RDLi_SEAB_2019_01_01_{h:02}00.ruv")).display().to_string())
        .collect();
    let fit = |name: &str, extra: &[&str]| {
        let model = dir.path().join(name);
        let mut args: Vec<String> = ["currents", "fit"].iter().map(|s| s.to_string()).collect();
        args.extend(files.iter().cloned());
        args.extend(["--hidden", "2", "--epochs", "3", "--out", model.to_str().unwrap()].iter().map(|s| s.to_string()));
        args.extend(extra.iter().map(|s| s.to_string()));
        let argv: Vec<&str> = args.iter().map(String::as_str).collect();
        (silentrun(&argv), model)
    };
    // Default: the original space, said in the report and the model; the epochs as CSV beside it.
    let ((ok, out, err), model) = fit("a.json", &["--record-epochs"]);
    assert!(ok, "{err}");
    assert!(out.contains("error space original"), "{out}");
    let json: serde_json::Value = serde_json::from_slice(&std::fs::read(&model).unwrap()).unwrap();
    assert_eq!(json["training"]["error_space"], "original");
    let csv = std::fs::read_to_string(dir.path().join("a.epochs.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], "epoch,ssE_m2_s2,ssX,gamma,alpha,beta_s2_m2,mu,gradient_m2_s2");
    assert_eq!(lines.len(), 1 + 4, "epochs 0 to 3:\n{csv}");
    let first: Vec<f64> = lines[1].split(',').map(|v| v.parse().unwrap()).collect();
    assert_eq!(first[0], 0.0);
    assert_eq!(first[1], json["training"]["history"][0]["e_d"].as_f64().unwrap());
    assert_eq!(first[3], 14.0, "γ starts at N = 6·2 + 2");
    // The CSV is not replaced unless asked.
    std::fs::remove_file(&model).unwrap();
    let ((ok, _, err), _) = fit("a.json", &["--record-epochs"]);
    assert!(!ok && err.contains("a.epochs.csv") && err.contains("--force"), "{err}");

    // The normalised space, from given weights (MATLAB order, N = 14).
    let weights = dir.path().join("w0.csv");
    let w0: Vec<String> = (0..14).map(|q| format!("{}", 0.5 * (q as f64 + 0.3).sin())).collect();
    std::fs::write(&weights, w0[..7].join(",") + "\n" + &w0[7..].join("\n") + "\n").unwrap();
    let ((ok, out, err), model) =
        fit("n.json", &["--error-space", "normalized", "--init-weights", weights.to_str().unwrap(), "--record-epochs"]);
    assert!(ok, "{err}");
    assert!(out.contains("error space normalized") && out.contains("initial weights from"), "{out}");
    let json: serde_json::Value = serde_json::from_slice(&std::fs::read(&model).unwrap()).unwrap();
    assert_eq!(json["training"]["error_space"], "normalized");
    let e_w0: f64 = w0.iter().map(|v| v.parse::<f64>().unwrap().powi(2)).sum();
    let got = json["training"]["history"][0]["e_w"].as_f64().unwrap();
    assert!((got - e_w0).abs() < 1e-12 * e_w0, "E_W at epoch 0 is {got}, the given weights' {e_w0}");
    let csv = std::fs::read_to_string(dir.path().join("n.epochs.csv")).unwrap();
    assert!(csv.starts_with("epoch,ssE_scaled2,ssX,"), "{csv}");

    // Refused: a weight file of the wrong length (naming file, line and count), a bad space.
    std::fs::write(&weights, w0[..13].join("\n") + "\n").unwrap();
    let ((ok, _, err), _) = fit("w.json", &["--init-weights", weights.to_str().unwrap()]);
    assert!(!ok && err.contains("w0.csv") && err.contains("line 13") && err.contains("expected 14"), "{err}");
    std::fs::write(&weights, "0.1\nabc\n").unwrap();
    let ((ok, _, err), _) = fit("w.json", &["--init-weights", weights.to_str().unwrap()]);
    assert!(!ok && err.contains("w0.csv") && err.contains("line 2") && err.contains("`abc`"), "{err}");
    let ((ok, _, err), _) = fit("w.json", &["--error-space", "scaled"]);
    assert!(!ok && err.contains("--error-space") && err.contains("original") && err.contains("normalized"), "{err}");
    assert!(!dir.path().join("w.json").exists());
}

/// The day aggregated along time (shared data, when present): its time
/// coordinate has missing values, which are dropped and reported.
#[test]
fn aggregated_file_with_missing_times_is_read_or_refused_clearly() {
    let f = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/data/codar/totals/2019-01-01/20190101T000000Z-20190101T230000Z_aggregated.nc");
    if !f.exists() {
        eprintln!("skipped: {} is not here", f.display());
        return;
    }
    let out = Command::new(env!("CARGO_BIN_EXE_silentrun"))
        .env("SILENTRUN_CACHE_DIR", concat!(env!("CARGO_TARGET_TMPDIR"), "/silentrun-cache"))
        .args(["currents", "info", f.to_str().unwrap()])
        .output()
        .unwrap();
    let (stdout, stderr) = (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(out.status.success(), "{stderr}");
    for needle in [
        "time: 1 of 24 values of `time` are missing (equal to its _FillValue 0, or not finite); those slices are dropped (indices 0)",
        "series: 1 file, one time series",
        "times: 23 from 2019-01-01T01:00:00Z to 2019-01-01T23:00:00Z, every 1 h",
        "2019-01-01T12:00:00Z     379  0.128..0.460 m/s (0.296)",
    ] {
        assert!(stdout.contains(needle), "`{needle}` missing:\n{stdout}");
    }
    // Cut short, it is read (the cut missed everything read) or refused naming the file, never a panic.
    let dir = tempfile::tempdir().unwrap();
    let bytes = std::fs::read(&f).unwrap();
    for (k, len) in [100, bytes.len() / 3, bytes.len() / 2, bytes.len() - 1000].into_iter().enumerate() {
        let name = format!("cut{k}.nc");
        let cut = dir.path().join(&name);
        std::fs::write(&cut, &bytes[..len]).unwrap();
        if k < 2 {
            refused(&["currents", "info", cut.to_str().unwrap()], &[&name]);
        } else {
            let (ok, _, err) = silentrun(&["currents", "info", cut.to_str().unwrap()]);
            assert!(ok || (err.contains(&name) && !err.contains("panicked")), "{err}");
        }
    }
}

/// The 24 hourly totals of 2019-01-01 (shipped): each file, then the series they make.
#[test]
fn info_summarises_a_series_hour_by_hour() {
    let files: Vec<String> = (0..24)
        .map(|h| data(&format!("codar/totals/2019-01-01/RU_MARA_20190101T{h:02}0000Z.nc")).display().to_string())
        .collect();
    let mut args = vec!["currents", "info"];
    args.extend(files.iter().map(String::as_str));
    let (ok, out, err) = silentrun(&args);
    assert!(ok, "{err}");
    for needle in [
        "time(time) standard_name=time units=days since 2006-01-01",
        "u(time, z, lat, lon) standard_name=surface_eastward_sea_water_velocity units=cm/s",
        "(the same variables as the file before)",
        "series: 24 files, one time series",
        "times: 24 from 2019-01-01T00:00:00Z to 2019-01-01T23:00:00Z, every 1 h",
        "per time in the region lon -74.1..-72.7, lat 38.6..39.5 (24 lon × 17 lat = 408 cells)",
        "2019-01-01T06:00:00Z     364  0.013..0.352 m/s (0.132)",
        "2019-01-01T23:00:00Z     350  0.019..0.415 m/s (0.178)",
        "over all times: 350..395 valid cells per time, speed 0.004..0.473 m/s",
        "cells of the region missing at some times only: 71; at every time: 12",
    ] {
        assert!(out.contains(needle), "`{needle}` missing:\n{out}");
    }
    assert_eq!(out.matches("standard_name=time units").count(), 1, "variables listed once:\n{out}");
    // Another region, and the same file twice (a repeated time keeps the first).
    let (ok, out, err) =
        silentrun(&["currents", "info", &files[6], &files[7], &files[6], "--region", "-73.5,-73.3,39.0,39.1"]);
    assert!(ok, "{err}");
    for needle in [
        "times: 2 from 2019-01-01T06:00:00Z to 2019-01-01T07:00:00Z, every 1 h",
        "1 repeated time dropped (the first file's slice kept)",
        "region lon -73.5..-73.3, lat 39..39.1 (4 lon × 1 lat = 4 cells)",
    ] {
        assert!(out.contains(needle), "`{needle}` missing:\n{out}");
    }
}

/// Hourly totals 06:00 to 06:00 + `hours` − 1 h of 2019-01-01.
fn totals_hours(hours: usize) -> Vec<String> {
    (6..6 + hours)
        .map(|h| data(&format!("codar/totals/2019-01-01/RU_MARA_20190101T{h:02}0000Z.nc")).display().to_string())
        .collect()
}

/// A box of about 10 × 9 cells in the middle of the paper's region.
const SMALL_BOX: &str = "-73.7,-73.1,38.8,39.3";

#[test]
fn skill_scores_networks_and_interpolation_on_the_same_held_out_samples() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("skill.json");
    let files = totals_hours(5);
    let mut args: Vec<&str> = vec!["currents", "skill"];
    args.extend(files.iter().map(String::as_str));
    args.extend(["--region", SMALL_BOX, "--holdout-every", "2", "--networks", "3,auto+tidal"]);
    args.extend(["--hidden-candidates", "2,3", "--epochs", "25", "--json", json.to_str().unwrap()]);
    let (ok, out, err) = silentrun(&args);
    assert!(ok, "{err}");
    for needle in [
        "time: every 2nd time stamp held out",
        "space: every 4th cell held out at every time",
        "linear in time at the same cell",
        "mean of the four edge neighbours",
        "network s=3 ",
        "network s=auto(2,3) +tidal",
        "evidence of the candidates: s=2 ",
        "ranking by vector RMSE",
        "best: ",
    ] {
        assert!(out.contains(needle), "`{needle}` missing:\n{out}");
    }
    let t: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    let holdouts = t["holdouts"].as_array().unwrap();
    assert_eq!(holdouts.len(), 2);
    for h in holdouts {
        let compared = h["compared_samples"].as_u64().unwrap();
        assert!(compared > 20, "{h}");
        assert_eq!(h["interpolation"]["samples"].as_u64(), Some(compared));
        for n in h["networks"].as_array().unwrap() {
            assert_eq!(n["scores"]["network"]["samples"].as_u64(), Some(compared), "{n}");
            assert_eq!(n["scores"]["network_all"]["samples"], h["held_samples"], "{n}");
        }
    }
    // The JSON is not replaced unless asked; bad network names are refused naming the value.
    let (ok, _, err) = silentrun(&args);
    assert!(!ok && err.contains("skill.json") && err.contains("--force"), "{err}");
    let (ok, _, err) = silentrun(&["currents", "skill", &files[0], "--networks", "10+tide"]);
    assert!(!ok && err.contains("`10+tide`") && err.contains("+tidal"), "{err}");
}

#[test]
fn info_reports_the_series_then_its_held_out_skill() {
    let files = totals_hours(6);
    let mut args: Vec<&str> = vec!["currents", "info"];
    args.extend(files.iter().map(String::as_str));
    args.extend(["--region", SMALL_BOX, "--skill", "2,3+tidal"]);
    let (ok, out, err) = silentrun(&args);
    assert!(ok, "{err}");
    let series = out.find("series").unwrap_or_else(|| panic!("no series summary:\n{out}"));
    let skill = out.find("held-out skill: ").unwrap_or_else(|| panic!("no skill table:\n{out}"));
    assert!(series < skill, "the summary comes first:\n{out}");
    for needle in ["network s=2 ", "network s=3 +tidal", "interpolation", "ranking by vector RMSE"] {
        assert!(out[skill..].contains(needle), "`{needle}` missing:\n{out}");
    }
    // Without --skill nothing is fitted; with too few hours for the time hold-out, it says so.
    let (ok, out, _) = silentrun(&args[..args.len() - 2]);
    assert!(ok && !out.contains("held-out skill"), "{out}");
    let mut few: Vec<&str> = vec!["currents", "info"];
    few.extend(files[..3].iter().map(String::as_str));
    few.extend(["--region", SMALL_BOX, "--skill", "2"]);
    let (ok, out, err) = silentrun(&few);
    assert!(ok, "{err}");
    assert!(out.contains("ranking: none") && out.contains("every 4th time stamp"), "{out}");
}

#[test]
fn fit_with_cells_held_out_hidden_units_by_evidence_and_tidal_inputs() {
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("m.json");
    let files = totals_hours(4);
    let mut args: Vec<&str> = vec!["currents", "fit"];
    args.extend(files.iter().map(String::as_str));
    args.extend(["--region", SMALL_BOX, "--hidden", "auto", "--hidden-candidates", "2,3", "--tidal"]);
    args.extend(["--holdout-cells-every", "4", "--epochs", "20", "--out", model.to_str().unwrap()]);
    let (ok, out, err) = silentrun(&args);
    assert!(ok, "{err}");
    for needle in
        ["with tidal inputs: 7 inputs", "chosen by log evidence", "← kept", "interpolation in space:", "every 4th cell"]
    {
        assert!(out.contains(needle), "`{needle}` missing:\n{out}");
    }
    let json: serde_json::Value = serde_json::from_slice(&std::fs::read(&model).unwrap()).unwrap();
    assert_eq!(json["network"]["n_in"], 7);
    assert_eq!(json["tidal_periods_s"].as_array().unwrap().len(), 2);
    assert_eq!(json["hidden_candidates"].as_array().unwrap().len(), 2);
    assert!(json["training"]["log_evidence"].is_f64(), "{}", json["training"]);
    assert_eq!(json["holdout"]["holdout"]["kind"], "every-nth-cell");
    // The model samples with its tidal inputs.
    let (ok, out, err) =
        silentrun(&["currents", "sample", model.to_str().unwrap(), "--at", "-73.4,39.05,2019-01-01T07:30:00Z"]);
    assert!(ok && out.contains("u = "), "{err}");
    // Refused: both hold-outs at once; given initial weights with auto.
    let (ok, _, err) = silentrun(&[
        "currents",
        "fit",
        &files[0],
        "--holdout-every",
        "4",
        "--holdout-cells-every",
        "4",
        "--out",
        "x.json",
    ]);
    assert!(!ok && err.contains("--holdout-cells-every"), "{err}");
    let (ok, _, err) =
        silentrun(&["currents", "fit", &files[0], "--hidden", "auto", "--init-weights", "w.csv", "--out", "x.json"]);
    assert!(!ok && err.contains("--hidden S, not auto"), "{err}");
    let (ok, _, err) = silentrun(&["currents", "fit", &files[0], "--hidden", "many", "--out", "x.json"]);
    assert!(!ok && err.contains("or give auto"), "{err}");
}
