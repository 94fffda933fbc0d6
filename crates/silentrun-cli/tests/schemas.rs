//! The JSON Schemas of `schemas/` against real outputs: every JSON document
//! that every command writes validates against its schema (and a document
//! with a misspelt scenario key does not), and the checked-in schemas are
//! those `silentrun schema` generates (a regression check: regenerate them
//! with `silentrun schema --out schemas --force` when an output changes).

mod common;
use common::{short_scenario, silentrun};

use std::path::{Path, PathBuf};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn ok(args: &[&str]) -> String {
    let out = silentrun(args);
    assert!(out.status.success(), "silentrun {args:?} failed:\n{}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

fn schema(name: &str) -> serde_json::Value {
    let path = repo().join(format!("schemas/{name}.schema.json"));
    serde_json::from_str(&std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))).unwrap()
}

/// The schema's complaints about `instance` (empty: valid).
fn complaints(name: &str, instance: &serde_json::Value) -> Vec<String> {
    let validator = jsonschema::validator_for(&schema(name)).unwrap_or_else(|e| panic!("{name}: not a schema: {e}"));
    validator.iter_errors(instance).map(|e| format!("{} at {}", e, e.instance_path())).collect()
}

fn check(name: &str, file: &Path) {
    let text = std::fs::read_to_string(file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
    let instance: serde_json::Value = serde_json::from_str(&text).unwrap();
    let errors = complaints(name, &instance);
    assert!(
        errors.is_empty(),
        "{} does not follow schemas/{name}.schema.json:\n  {}",
        file.display(),
        errors.join("\n  ")
    );
}

#[test]
fn the_checked_in_schemas_are_what_silentrun_generates() {
    let listed = ok(&["schema"]);
    let names: Vec<&str> = listed.lines().skip(1).filter_map(|l| l.split_whitespace().next()).collect();
    assert!(names.len() >= 13, "{listed}");
    let mut on_disk: Vec<String> = std::fs::read_dir(repo().join("schemas"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|f| f.ends_with(".schema.json"))
        .collect();
    on_disk.sort();
    let mut expected: Vec<String> = names.iter().map(|n| format!("{n}.schema.json")).collect();
    expected.sort();
    assert_eq!(on_disk, expected, "schemas/ holds exactly the generated schemas");
    for n in names {
        let generated = ok(&["schema", n]);
        let saved = std::fs::read_to_string(repo().join(format!("schemas/{n}.schema.json"))).unwrap();
        assert!(generated == saved, "schemas/{n}.schema.json is stale: run `silentrun schema --out schemas --force`");
    }
    let out = silentrun(&["schema", "no-such"]);
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("the schemas are"));
}

#[test]
fn the_default_runs_geojson_is_valid_and_inside_the_papers_region() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    ok(&["run", "--out", out.to_str().unwrap()]);
    let path = out.join("run.geojson");
    check("geojson", &path);
    let text = std::fs::read_to_string(&path).unwrap();
    // An independent reader (the georust `geojson` crate) parses it as a FeatureCollection.
    let parsed: geojson::GeoJson = text.parse().expect("run.geojson parses as GeoJSON");
    let geojson::GeoJson::FeatureCollection(fc) = parsed else { panic!("not a FeatureCollection") };
    let paths: Vec<&geojson::Feature> = fc
        .features
        .iter()
        .filter(|f| f.properties.as_ref().and_then(|p| p.get("kind")).and_then(|k| k.as_str()) == Some("vehicle_path"))
        .collect();
    assert_eq!(paths.len(), 5, "the default's five vehicles");
    // trajectories.csv's lon_deg, lat_deg columns (the 5th and 6th), vehicle by vehicle.
    let csv = std::fs::read_to_string(out.join("trajectories.csv")).unwrap();
    let mut csv_points: Vec<Vec<(f64, f64)>> = vec![Vec::new(); 5];
    for line in csv.lines().skip(1) {
        let cells: Vec<&str> = line.split(',').collect();
        let j: usize = cells[1].parse().unwrap();
        csv_points[j].push((cells[4].parse().unwrap(), cells[5].parse().unwrap()));
    }
    let mut points = 0;
    for (j, f) in paths.into_iter().enumerate() {
        let Some(geojson::Value::LineString(line)) = f.geometry.as_ref().map(|g| &g.value) else {
            panic!("a vehicle path is a LineString")
        };
        // The GeoJSON and the CSV give every point the same longitude and latitude, to the digit.
        let geo: Vec<(f64, f64)> = line.iter().map(|p| (p[0], p[1])).collect();
        assert!(geo == csv_points[j], "vehicle {j}: run.geojson's path differs from trajectories.csv's lon/lat");
        for p in line {
            let (lon, lat) = (p[0], p[1]);
            assert!(
                (-74.1..=-72.7).contains(&lon) && (38.6..=39.5).contains(&lat),
                "({lon}, {lat}) outside the paper's region"
            );
            points += 1;
        }
    }
    assert!(points > 10_000, "{points} path points");
}

#[test]
fn every_json_output_follows_its_schema() {
    let dir = tempfile::tempdir().unwrap();
    let d = |p: &str| dir.path().join(p);
    let scenario = short_scenario(dir.path());
    let sc = scenario.to_str().unwrap();

    ok(&["run", sc, "--out", d("run").to_str().unwrap()]);
    check("metrics", &d("run/metrics.json"));
    check("currents", &d("run/currents.json"));
    check("manifest", &d("run/manifest.json"));

    ok(&[
        "compare",
        sc,
        "--runs",
        "2",
        "--strategies",
        "potential-field,minimum-energy",
        "--optimal",
        "--out",
        d("cmp").to_str().unwrap(),
    ]);
    check("compare", &d("cmp/compare.json"));
    check("compare-optimal", &d("cmp/optimal.json"));
    check("manifest", &d("cmp/manifest.json"));

    ok(&[
        "compare",
        sc,
        "--runs",
        "2",
        "--strategies",
        "minimum-energy",
        "--shard",
        "1/2",
        "--out",
        d("shard").to_str().unwrap(),
    ]);
    check("compare-shard", &d("shard/shard.json"));
    check("manifest", &d("shard/manifest.json"));

    ok(&["optimal", sc, "--resolution-m", "1000", "--refine", "0", "--out", d("opt").to_str().unwrap()]);
    check("optimal", &d("opt/optimal.json"));
    ok(&["breach", sc, "--from", "west", "--to", "east", "--resolution-m", "1000", "--out", d("br").to_str().unwrap()]);
    check("breach", &d("br/breach.json"));
    ok(&["sweep", sc, "--set", "planner.w_exposure=300,1000", "--runs", "1", "--out", d("sw").to_str().unwrap()]);
    check("sweep", &d("sw/sweep.json"));

    // Provenance: the version and the digest of the scenario file written beside the output.
    for (doc, toml) in [
        ("opt/optimal.json", "opt/scenario.resolved.toml"),
        ("br/breach.json", "br/scenario.resolved.toml"),
        ("sw/sweep.json", "sw/scenario.toml"),
    ] {
        let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(d(doc)).unwrap()).unwrap();
        let digest = silentrun::output::sha256_hex(&std::fs::read(d(toml)).unwrap());
        assert_eq!(v["scenario_sha256"], serde_json::Value::from(digest), "{doc}");
        assert_eq!(v["silentrun_version"], env!("CARGO_PKG_VERSION"), "{doc}");
    }
    let m: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(d("run/manifest.json")).unwrap()).unwrap();
    let digest = silentrun::output::sha256_hex(&std::fs::read(d("run/scenario.resolved.toml")).unwrap());
    assert_eq!(m["scenario_sha256"], serde_json::Value::from(digest));

    let hours: Vec<String> = (6..10)
        .map(|h| {
            repo().join(format!("data/codar/totals/2019-01-01/RU_MARA_20190101T{h:02}0000Z.nc")).display().to_string()
        })
        .collect();
    let mut fit: Vec<&str> = vec!["currents", "fit"];
    fit.extend(hours.iter().map(String::as_str));
    let model = d("model.json");
    fit.extend([
        "--region",
        "-73.7,-73.1,38.8,39.3",
        "--hidden",
        "2",
        "--epochs",
        "20",
        "--out",
        model.to_str().unwrap(),
    ]);
    ok(&fit);
    check("network-model", &model);
    let mut skill: Vec<&str> = vec!["currents", "skill"];
    skill.extend(hours.iter().map(String::as_str));
    let table = d("skill.json");
    skill.extend(["--region", "-73.7,-73.1,38.8,39.3", "--holdout-every", "2", "--networks", "2"]);
    skill.extend(["--epochs", "20", "--json", table.to_str().unwrap()]);
    ok(&skill);
    check("skill", &table);

    // Scenario files, as TOML: the default, the scenario a user gets from `silentrun scenario`,
    // and a misspelt key, which the schema refuses as silentrun does.
    for text in [silentrun::scenario::DEFAULT_SCENARIO_TOML.to_string(), std::fs::read_to_string(&scenario).unwrap()] {
        let v: serde_json::Value = toml::from_str(&text).unwrap();
        let errors = complaints("scenario", &v);
        assert!(errors.is_empty(), "{errors:?}");
    }
    let bad: serde_json::Value =
        toml::from_str(&silentrun::scenario::DEFAULT_SCENARIO_TOML.replace("[region]", "[region]\nwidth_kms = 3.0"))
            .unwrap();
    assert!(!complaints("scenario", &bad).is_empty(), "a misspelt key is refused");
}
