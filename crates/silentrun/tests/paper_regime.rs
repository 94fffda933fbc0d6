//! `examples/paper_regime.toml`: the default with the network across 3 of every 5 vehicles'
//! straight runs (`vehicles.random.contested_fraction = 0.6`), checked on seeds 1, 2 and 3
//! (`silentrun compare examples/paper_regime.toml --runs 20 --seed S`) against the requirements
//! of the paper's regime: the straight runs detected 3 to 5 times per run of 5, and the potential
//! field arriving and beating minimum energy over the vehicles both brought to their goals. The
//! thresholds are the requirements, not measured values. (The guided strategy and the optimum
//! are left to `compare --optimal`: README, "The paper's regime".)

use silentrun::experiment::{CompareReport, StrategySummary, compare_in};
use silentrun::planner::{minimum_energy, obstacle_avoidance, potential_field};
use silentrun::registry::Registry;
use silentrun::scenario::ScenarioSpec;

const FILE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/paper_regime.toml");

fn example() -> ScenarioSpec {
    let text = std::fs::read_to_string(FILE).unwrap();
    ScenarioSpec::from_toml_str(&text, FILE).unwrap()
}

fn report(seed: u64) -> CompareReport {
    let mut spec = example();
    spec.seed = seed;
    let registry = Registry::builtin();
    let names = [potential_field::NAME, minimum_energy::NAME, obstacle_avoidance::NAME].map(String::from);
    let strategies = registry.strategies_named(&names, "--strategies").unwrap();
    compare_in(&registry, &spec, FILE, 20, &strategies, &|| {}).unwrap()
}

fn by<'a>(r: &'a CompareReport, name: &str) -> &'a StrategySummary {
    r.summary.iter().find(|x| x.strategy == name).unwrap()
}

#[test]
fn the_example_is_the_default_with_its_four_changes() {
    let mut default = ScenarioSpec::paper_default();
    let random = default.vehicles.random.as_mut().unwrap();
    random.contested_fraction = 0.6;
    random.quiet_start_s = 3600.0;
    default.sensors.random.as_mut().unwrap().noise_sigma = 0.01;
    default.planner.potential_field.detection_margin_sigma = 10.0;
    default.planner.guided.detection_margin_sigma = 10.0;
    assert_eq!(example(), default, "examples/paper_regime.toml drifted from the built-in default");
}

#[test]
fn in_the_paper_regime_the_straight_runs_are_detected_and_the_potential_field_is_not() {
    for seed in [1, 2, 3] {
        let r = report(seed);
        // The regime: minimum energy and obstacle avoidance detected 3 to 5 times per run of 5 (the paper: 4.0).
        for name in [minimum_energy::NAME, obstacle_avoidance::NAME] {
            let s = by(&r, name);
            assert!(
                (3.0..=5.0).contains(&s.detections.mean),
                "seed {seed} {name}: {} detections per run",
                s.detections.mean
            );
            assert!(s.arrival_rate >= 0.95 && !s.low_arrivals, "seed {seed} {name}: {} arrived", s.arrival_rate);
        }
        let field = by(&r, potential_field::NAME);
        assert!(field.arrival_rate >= 0.97, "seed {seed}: {field:?}");
        let pf = r.paired.iter().find(|p| p.strategy == potential_field::NAME).unwrap();
        assert!(pf.vehicles >= 95, "seed {seed}: {} vehicles compared", pf.vehicles);
        assert!(pf.exposure_ratio.unwrap() <= 0.6, "seed {seed}: {pf:?}");
        assert!(pf.detection_ratio.unwrap() <= 0.25, "seed {seed}: {pf:?}");
        assert!(pf.power_ratio.unwrap() <= 1.15, "seed {seed}: {pf:?}");
        for s in &r.summary {
            let totals = (s.collisions_total, s.obstacle_entries_total, s.boundary_exits_total);
            assert_eq!(totals, (0, 0, 0), "seed {seed} {}", s.strategy);
        }
    }
}
