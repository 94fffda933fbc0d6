//! Plan on a belief, execute on the truth (`[planning_currents]`): the compare
//! reports both, and a belief equal to the truth changes nothing.

use silentrun::currents::CurrentsSpec;
use silentrun::experiment::compare;
use silentrun::scenario::ScenarioSpec;

/// The default scenario cut to one hour with goals 5–6 km away (none contested), in a uniform current.
fn short(truth: [f64; 2]) -> ScenarioSpec {
    let text = silentrun::scenario::DEFAULT_SCENARIO_TOML
        .replace("end_s = 21600.0", "end_s = 3600.0")
        .replace("goal_distance_km = [30.0, 34.5]", "goal_distance_km = [5.0, 6.0]")
        // Goals this near cannot be contested (a straight run from a quiet start to a quiet goal
        // that meets θ is at least 8 km long).
        .replace("contested_fraction = 0.6", "contested_fraction = 0.0");
    let mut spec = ScenarioSpec::from_toml_str(&text, "short.toml").unwrap();
    spec.currents = CurrentsSpec::Uniform { velocity_mps: truth };
    spec
}

#[test]
fn a_belief_equal_to_the_truth_changes_nothing() {
    let plain = short([0.2, -0.1]);
    let mut believing = plain.clone();
    believing.planning_currents = Some(plain.currents.clone());
    let a = compare(&plain, "short.toml", 3, &|| {}).unwrap();
    let b = compare(&believing, "short.toml", 3, &|| {}).unwrap();
    assert!(a.belief.is_none());
    let belief = b.belief.as_ref().expect("a compare with [planning_currents] reports the oracle");
    // The same simulations three times: without a belief, with the belief, and the oracle.
    for ((x, y), z) in a.per_run.iter().zip(&b.per_run).zip(&belief.oracle_per_run) {
        for ((p, q), r) in x.outcomes.iter().zip(&y.outcomes).zip(&z.outcomes) {
            for ((u, v), w) in p.vehicles.iter().zip(&q.vehicles).zip(&r.vehicles) {
                assert_eq!(u.exposure_e_m, v.exposure_e_m);
                assert_eq!(u.power_m2_per_s, v.power_m2_per_s);
                assert_eq!(u.arrival_time_s, v.arrival_time_s);
                assert_eq!(v.exposure_e_m, w.exposure_e_m);
                assert_eq!(v.power_m2_per_s, w.power_m2_per_s);
                assert_eq!(u.belief_current_error_mps, None, "no belief, nothing to report");
                assert_eq!(v.belief_current_error_mps, Some(0.0));
                assert_eq!(w.belief_current_error_mps, Some(0.0));
                assert_eq!(v.ground_velocity_error_mps, w.ground_velocity_error_mps);
            }
        }
    }
    assert_eq!(a.summary, b.summary);
    assert_eq!(a.summary, belief.oracle_summary);
    for d in &belief.degradation {
        assert_eq!(d.arrival_rate[0], d.arrival_rate[1], "{d:?}");
        assert_eq!(d.detections_per_run[0], d.detections_per_run[1], "{d:?}");
        assert!(d.vehicles > 0, "{d:?}");
        assert_eq!(d.exposure_ratio, Some(1.0), "{d:?}");
        assert_eq!(d.power_ratio, Some(1.0), "{d:?}");
        assert_eq!(d.belief_current_error_mps, Some(0.0), "{d:?}");
    }
}

#[test]
fn a_wrong_belief_is_reported_against_the_truth() {
    // The truth: 0.4 m/s east. The belief: still water.
    let mut spec = short([0.4, 0.0]);
    spec.planning_currents = Some(CurrentsSpec::None);
    let report = compare(&spec, "short.toml", 3, &|| {}).unwrap();
    let belief = report.belief.as_ref().unwrap();
    let oracle = compare(&short([0.4, 0.0]), "short.toml", 3, &|| {}).unwrap();
    // The oracle is the compare of the truth itself.
    assert_eq!(belief.oracle_summary, oracle.summary);
    for d in &belief.degradation {
        // Every step's error is |(0.4, 0) − (0, 0)|.
        let e = d.belief_current_error_mps.unwrap();
        assert!((e - 0.4).abs() < 1e-12, "{d:?}");
    }
    // Strategies that follow the current (w_E' > 0) steer differently without it: their power
    // against the true current changes.
    let me = belief.degradation.iter().find(|d| d.strategy == "minimum-energy").unwrap();
    assert!(me.power_ratio.is_some_and(|r| r != 1.0), "{me:?}");
    // The report's own metrics are the belief's: power is measured against the truth.
    let md = report.to_markdown();
    assert!(md.contains("Planned on a belief, executed on the truth"), "{md}");
}

#[test]
fn a_remus_trusting_a_wrong_belief_drifts_off_its_course() {
    // REMUS 100s: the autopilot's feed-forward uses the belief, its ground-speed loop the truth.
    let remus = |mut s: ScenarioSpec| {
        s.vehicles.vehicle = "remus100".into();
        s.vehicles.speed_mps = 1.5;
        s
    };
    let truth = remus(short([0.3, 0.2]));
    let mut same = truth.clone();
    same.planning_currents = Some(truth.currents.clone());
    let a = compare(&truth, "short.toml", 1, &|| {}).unwrap();
    let b = compare(&same, "short.toml", 1, &|| {}).unwrap();
    assert_eq!(a.summary, b.summary, "a belief equal to the truth changes nothing for REMUS either");
    let mut wrong = truth.clone();
    wrong.planning_currents = Some(CurrentsSpec::None);
    let c = compare(&wrong, "short.toml", 1, &|| {}).unwrap();
    for d in &c.belief.as_ref().unwrap().degradation {
        let [believing, knowing] = d.ground_velocity_error_mps.map(Option::unwrap);
        // No feed-forward for a 0.36 m/s cross current: the course drifts.
        assert!(believing > knowing + 0.02, "{d:?}");
    }
}

#[test]
fn planning_currents_are_checked_and_named() {
    let text = silentrun::scenario::DEFAULT_SCENARIO_TOML.to_string()
        + "\n[planning_currents]\nsource = \"uniform\"\nvelocity_mps = [1e9, 0.0]\n";
    let err = ScenarioSpec::from_toml_str(&text, "belief.toml").unwrap_err().to_string();
    assert!(err.contains("planning_currents") && err.contains("belief.toml"), "{err}");
}
