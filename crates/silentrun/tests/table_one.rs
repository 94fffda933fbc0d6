//! The engine's acceptance on the built-in default scenario: the Table I
//! experiment with 20 runs, seed 1 (`silentrun compare --runs 20 --seed 1`).

use silentrun::experiment::compare;
use silentrun::metrics::Outcome;
use silentrun::planner::{guided, minimum_energy, obstacle_avoidance, potential_field};
use silentrun::scenario::{DEFAULT_SCENARIO_NAME, ScenarioSpec};

#[test]
fn potential_field_beats_the_baselines_as_in_table_one() {
    let mut spec = ScenarioSpec::paper_default();
    spec.seed = 1;
    let report = compare(&spec, DEFAULT_SCENARIO_NAME, 20, &|| {}).unwrap();
    let by = |s: &str| report.summary.iter().find(|x| x.strategy == s).unwrap();
    let (pf, me, oa) = (by(potential_field::NAME), by(minimum_energy::NAME), by(obstacle_avoidance::NAME));

    assert!(pf.exposure_mean_e_m.mean <= 0.6 * me.exposure_mean_e_m.mean, "{pf:?} vs {me:?}");
    assert!(pf.exposure_mean_e_m.mean <= 0.6 * oa.exposure_mean_e_m.mean, "{pf:?} vs {oa:?}");
    assert!(pf.detections.mean <= 0.5 * me.detections.mean);
    assert!(pf.detections.mean <= 0.5 * oa.detections.mean);
    assert!(pf.power_total_m2_per_s.mean <= 1.15 * me.power_total_m2_per_s.mean);

    // The guided strategy (issue 5) reaches its goals on near-optimal paths: at least 25 % less
    // exposure than either baseline, no more detections, at least as many arrivals.
    let guided = by(guided::NAME);
    for base in [me, oa] {
        assert!(guided.exposure_mean_e_m.mean <= 0.75 * base.exposure_mean_e_m.mean, "{guided:?} vs {base:?}");
        assert!(guided.detections.mean <= base.detections.mean, "{guided:?} vs {base:?}");
        assert!(guided.arrivals.mean >= base.arrivals.mean, "{guided:?} vs {base:?}");
    }

    for run in &report.per_run {
        for o in &run.outcomes {
            assert_eq!(o.fleet.collisions, 0, "run {} {}", run.run, o.strategy);
            assert_eq!(o.fleet.obstacle_entries, 0, "run {} {}", run.run, o.strategy);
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
