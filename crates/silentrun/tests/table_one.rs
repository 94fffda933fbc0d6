//! The Table I experiment on the built-in default scenario, 20 runs, on
//! seeds 1, 2 and 3 (`silentrun compare --runs 20 --seed S`), checked against
//! the requirements of the paper's regime: arrivals first, then the potential
//! field against minimum energy over the vehicles both brought to their
//! goals. The thresholds are the requirements, not measured values.

use silentrun::experiment::{CompareReport, StrategySummary, compare};
use silentrun::metrics::Outcome;
use silentrun::planner::{guided, minimum_energy, obstacle_avoidance, potential_field};
use silentrun::scenario::{DEFAULT_SCENARIO_NAME, ScenarioSpec};

fn report(seed: u64) -> CompareReport {
    let mut spec = ScenarioSpec::paper_default();
    spec.seed = seed;
    compare(&spec, DEFAULT_SCENARIO_NAME, 20, &|| {}).unwrap()
}

fn by<'a>(r: &'a CompareReport, name: &str) -> &'a StrategySummary {
    r.summary.iter().find(|x| x.strategy == name).unwrap()
}

#[test]
fn the_potential_field_arrives_and_beats_minimum_energy_on_three_seeds() {
    for seed in [1, 2, 3] {
        let r = report(seed);
        // The paper's regime: the straight runs (minimum energy, obstacle avoidance) detected 3 to 5
        // times per run of 5 (the paper: 4.0).
        for name in [minimum_energy::NAME, obstacle_avoidance::NAME] {
            let d = by(&r, name).detections.mean;
            assert!((3.0..=5.0).contains(&d), "seed {seed} {name}: {d} detections per run");
        }
        // Arrivals first: the potential field at least 97 %, every other strategy at least 95 %.
        assert!(by(&r, potential_field::NAME).arrival_rate >= 0.97, "seed {seed}: {:?}", by(&r, potential_field::NAME));
        for name in [minimum_energy::NAME, obstacle_avoidance::NAME, guided::NAME] {
            let s = by(&r, name);
            assert!(s.arrival_rate >= 0.95 && !s.low_arrivals, "seed {seed} {name}: {} arrived", s.arrival_rate);
        }
        // Over the vehicles that reached their goal with both: at most 0.6 of minimum energy's exposure
        // (the paper: 0.52), at most 0.25 of its detections (the paper: 0.15), at most 15 % more power
        // (the paper: 8 %).
        let pf = r.paired.iter().find(|p| p.strategy == potential_field::NAME).unwrap();
        assert!(pf.vehicles >= 95, "seed {seed}: {} vehicles compared", pf.vehicles);
        assert!(pf.exposure_ratio.unwrap() <= 0.6, "seed {seed}: {pf:?}");
        assert!(pf.detection_ratio.unwrap() <= 0.25, "seed {seed}: {pf:?}");
        assert!(pf.power_ratio.unwrap() <= 1.15, "seed {seed}: {pf:?}");
        // No collision, obstacle entry or exit from S, for any strategy; every vehicle says how it ended.
        for run in &r.per_run {
            for o in &run.outcomes {
                let f = &o.fleet;
                let (run, s) = (run.run, &o.strategy);
                assert_eq!(
                    (f.collisions, f.obstacle_entries, f.boundary_exits),
                    (0, 0, 0),
                    "seed {seed} run {run} {s}"
                );
                for v in &o.vehicles {
                    match &v.outcome {
                        Outcome::Arrived => assert!(v.arrived && v.arrival_time_s.is_some()),
                        Outcome::TimeLimit { reason } => assert!(!v.arrived && reason.contains("km from the goal")),
                        Outcome::NoGoal => panic!("the default fleet has goals"),
                    }
                }
            }
        }
    }
}

#[test]
fn a_strategy_that_stops_short_is_flagged() {
    // The paper's terms alone (every addition off): the vehicles hide instead of arriving.
    let mut spec = ScenarioSpec::paper_default();
    spec.planner.potential_field = silentrun::planner::PotentialFieldSpec::PAPER;
    spec.planner.local_minima.escape = silentrun::planner::EscapeMode::RandomWalk;
    let r = silentrun::experiment::compare_in(
        &silentrun::registry::Registry::builtin(),
        &spec,
        DEFAULT_SCENARIO_NAME,
        3,
        &silentrun::registry::Registry::builtin()
            .strategies_named(&[potential_field::NAME.into(), minimum_energy::NAME.into()], "test")
            .unwrap(),
        &|| {},
    )
    .unwrap();
    let pf = by(&r, potential_field::NAME);
    assert!(pf.low_arrivals && pf.arrival_rate < 0.95, "{pf:?}");
    let md = r.to_markdown();
    assert!(md.contains("⚠"), "the Markdown table flags it:\n{md}");
    let row = md.lines().find(|l| l.contains("**arrivals**")).unwrap();
    assert!(md.find("**arrivals**") < md.find("exposure per vehicle"), "arrivals come first");
    assert!(row.contains(&format!("{}/{}", pf.arrived_vehicles, pf.vehicles)), "{row}");
}
