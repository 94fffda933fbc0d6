use super::*;
use crate::planner::potential_field::PotentialField;
use crate::scenario::{ScenarioSpec, resolve};
use crate::sim::{TrajectoryLog, simulate};

/// 2 vehicles, 2 sensors (one fixed, one moving), 1 obstacle, 10 minutes.
const TINY: &str = r#"
    seed = 3
    [region]
    width_km = 20.0
    height_km = 10.0
    [time]
    end_s = 600.0
    [detection]
    threshold = 1.0
    [[sensors.list]]
    k = 10.0
    alpha = 2.0
    noise_sigma = 0.0
    path = { kind = "fixed", at_km = [10.0, 8.0] }
    [[sensors.list]]
    k = 20.0
    alpha = 2.0
    noise_sigma = 0.0
    path = { kind = "linear", from_km = [15.0, 2.0], velocity_mps = [0.0, 1.0], t_ref_s = 0.0 }
    [obstacles]
    sensing_range_km = 5.0
    [[obstacles.list]]
    vertices_km = [[7.0, 4.0], [9.0, 4.0], [9.0, 6.0], [7.0, 6.0]]
    [[vehicles.list]]
    start_km = [3.0, 5.0]
    goal_km = [17.0, 5.0]
    [[vehicles.list]]
    start_km = [3.0, 1.5]
    goal_km = [17.0, 1.5]
    [currents]
    source = "uniform"
    velocity_mps = [0.1, 0.0]
"#;

fn tiny() -> (World, Vec<TrajectoryRow>, RunOutcome) {
    let spec = ScenarioSpec::from_toml_str(TINY, "tiny").unwrap();
    let world = World::build(&resolve(&spec, 0).unwrap()).unwrap();
    let mut log = TrajectoryLog::default();
    let outcome = simulate(&world, &PotentialField, 0, &mut log).unwrap();
    (world, log.rows, outcome)
}

fn embedded(html: &str) -> serde_json::Value {
    let open = format!(r#"<script type="application/json" id="{DATA_ELEMENT_ID}">"#);
    let start = html.find(&open).expect("data element") + open.len();
    let end = start + html[start..].find("</script>").expect("end of the data element");
    serde_json::from_str(&html[start..end]).expect("valid JSON")
}

#[test]
fn embeds_the_run_with_the_right_counts() {
    let (world, rows, outcome) = tiny();
    let options = ReplayOptions::default();
    let html = replay_html(&world, &rows, &outcome, &options).unwrap();
    let d = embedded(&html);
    assert_eq!(d["format"], DATA_FORMAT);
    let frames = 600 / 30 + 1;
    assert_eq!(d["frame_count"], frames);
    assert_eq!(d["sensors"].as_array().unwrap().len(), 2);
    assert_eq!(d["obstacles"].as_array().unwrap().len(), 1);
    assert_eq!(d["vehicles"].as_array().unwrap().len(), 2);
    for s in d["sensors"].as_array().unwrap() {
        assert_eq!(s["x"].as_array().unwrap().len(), frames);
        assert_eq!(s["y"].as_array().unwrap().len(), frames);
    }
    // Detection radius where K/d^α = θ: √10 km and √20 km.
    assert!((d["sensors"][0]["radius_m"].as_f64().unwrap() - 10f64.sqrt() * 1000.0).abs() < 0.1);
    assert!((d["sensors"][1]["radius_m"].as_f64().unwrap() - 20f64.sqrt() * 1000.0).abs() < 0.1);
    // The moving sensor: 1 m/s north, so 600 m at the last frame.
    assert_eq!(d["sensors"][1]["y"][frames - 1], 2600);
    for (j, v) in d["vehicles"].as_array().unwrap().iter().enumerate() {
        let t_end = v["t_end"].as_f64().unwrap();
        let before = (0..frames).filter(|&i| (i as f64 * 30.0) < t_end).count();
        assert_eq!(v["x"].as_array().unwrap().len(), before + 1, "vehicle {j}");
        assert_eq!(v["heading"].as_array().unwrap().len(), before + 1, "vehicle {j}");
        assert_eq!(v["metrics"]["vehicle"], j);
        let last = rows.iter().rfind(|r| r.vehicle == j).unwrap();
        assert_eq!(v["x"].as_array().unwrap().last().unwrap(), &serde_json::json!(last.position.x.round() as i64));
    }
    // The obstacle (3 km ahead of vehicle 0 at t0, within the 5 km range) is sensed
    // by vehicle 0 when the rows say it first knew one.
    let o = &d["obstacles"][0];
    assert_eq!(o["vertices"].as_array().unwrap().len(), 4);
    let first_known = rows.iter().find(|r| r.known_obstacles > 0).unwrap();
    assert_eq!(o["sensed_t"].as_f64(), Some(first_known.t));
    assert_eq!(o["sensed_by"], first_known.vehicle);
    assert_eq!(o["sensed_t"].as_f64(), Some(0.0));
    // Currents: the grid at every sampled time.
    let c = &d["currents"];
    assert_eq!(c["times"].as_array().unwrap().len(), options.current_times);
    assert_eq!(c["u"][0].as_array().unwrap().len(), 18 * 16);
    assert_eq!(c["u"][3][7], 0.1);
    assert_eq!(c["v"][3][7], 0.0);
    assert_eq!(d["heat_grid"], serde_json::json!([150, 75]));
    assert_eq!(d["fleet"]["arrivals"], outcome.fleet.arrivals);
}

#[test]
fn is_self_contained_and_deterministic() {
    let (world, rows, outcome) = tiny();
    let options = ReplayOptions { title: "tiny </script><b>&".to_string(), ..ReplayOptions::default() };
    let html = replay_html(&world, &rows, &outcome, &options).unwrap();
    for needle in ["http://", "https://", "src=", "url(", "@import", "//cdn", "fonts.", "</script><b>"] {
        assert!(!html.contains(needle), "the page contains {needle:?}");
    }
    // The only href is the blank data: icon (which keeps browsers from asking for /favicon.ico).
    assert_eq!(html.matches("href=").count(), 1);
    assert!(html.contains(r#"<link rel="icon" href="data:,">"#));
    assert!(html.contains("Content-Security-Policy"));
    assert!(html.contains("default-src 'none'"));
    assert!(html.contains("<title>tiny &lt;/script&gt;&lt;b&gt;&amp;</title>"));
    assert_eq!(embedded(&html)["title"], "tiny </script><b>&");
    assert_eq!(html.matches("<script").count(), 2, "the data and the page's one inline script");
    assert!(!html.contains("{{"), "every placeholder is filled");
    assert_eq!(html, replay_html(&world, &rows, &outcome, &options).unwrap(), "same inputs, same bytes");
}

#[test]
fn rejects_bad_options_and_handles_an_empty_log() {
    let (world, rows, outcome) = tiny();
    for bad in [
        ReplayOptions { frame_interval_s: 0.0, ..ReplayOptions::default() },
        ReplayOptions { frame_interval_s: f64::NAN, ..ReplayOptions::default() },
        ReplayOptions { heat_grid: 1, ..ReplayOptions::default() },
        ReplayOptions { current_grid: [0, 4], ..ReplayOptions::default() },
        ReplayOptions { current_times: 0, ..ReplayOptions::default() },
    ] {
        assert!(matches!(replay_html(&world, &rows, &outcome, &bad), Err(Error::Invalid { .. })), "{bad:?}");
    }
    let d = embedded(&replay_html(&world, &[], &outcome, &ReplayOptions::default()).unwrap());
    assert_eq!(d["vehicles"][0]["x"].as_array().unwrap().len(), 0);
    assert!(d["obstacles"][0]["sensed_t"].is_null());
}

#[test]
fn frames_end_at_tf() {
    assert_eq!(frame_times(0.0, 600.0, 30.0).len(), 21);
    let f = frame_times(0.0, 610.0, 30.0);
    assert_eq!((f.len(), f[20], f[21]), (22, 600.0, 610.0));
    assert_eq!(frame_times(5.0, 5.0, 30.0), vec![5.0]);
}

#[test]
fn fill_replaces_once() {
    let out = fill("a {{X}} b {{Y}} {{Z}} {{", &[("X", "{{Y}}"), ("Y", "2")]);
    assert_eq!(out, "a {{Y}} b 2 {{Z}} {{");
}
