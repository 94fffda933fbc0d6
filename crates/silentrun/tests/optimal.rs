//! Optimal references on scenarios: the space–time optimum and breach analysis.

use silentrun::currents::NoCurrent;
use silentrun::optimal::breach::{Side, analyse};
use silentrun::optimal::reference::{ReferenceOptions, vehicle_optimum, vehicle_optimum_with_bound};
use silentrun::planner::guided;
use silentrun::registry::Registry;
use silentrun::scenario::{ScenarioSpec, resolve};
use silentrun::sim::{World, simulate};
use std::sync::Arc;

fn world(spec: &ScenarioSpec) -> World {
    World::build_with(&resolve(spec, 0).unwrap(), Arc::new(NoCurrent)).unwrap()
}

/// On the default scenario no vehicle that reached its goal did so with less
/// exposure than the optimum over goal-reaching paths (a violation would be a bug).
#[test]
fn no_arriving_vehicle_beats_the_optimum() {
    for seed in [1, 2] {
        let mut spec = ScenarioSpec::paper_default();
        spec.seed = seed;
        let w = world(&spec);
        let scene = w.reference_scene();
        let optima: Vec<_> = w
            .reference_vehicles()
            .iter()
            .map(|v| vehicle_optimum_with_bound(&scene, v, ReferenceOptions::default()).unwrap())
            .collect();
        let mut compared = 0;
        for s in Registry::builtin().strategies() {
            let out = simulate(&w, s.as_ref(), 0, &mut ()).unwrap();
            for (v, (o, lower)) in out.vehicles.iter().zip(&optima) {
                assert!(
                    o.arrival_time_s <= w.t_final() && o.length_m <= w.vehicles[v.vehicle].speed * w.t_final() + 1.0
                );
                // The bound is below the optimum and not vacuous (a vehicle whose arrival binds at tf
                // converges slowest: its 1000 m solve is ~20 % above the 500 m one).
                assert!(*lower <= o.exposure_e_m && *lower >= 0.7 * o.exposure_e_m, "{lower} vs {}", o.exposure_e_m);
                if v.arrived {
                    compared += 1;
                    // The optimum is an upper bound of the continuous one; the lower bound takes off its
                    // error estimated at 2h and the 16-neighbour metrication (2.75 %).
                    assert!(
                        v.exposure_e_m >= *lower,
                        "seed {seed} {} vehicle {}: {} < {lower} (optimum {})",
                        s.name(),
                        v.vehicle,
                        v.exposure_e_m,
                        o.exposure_e_m
                    );
                }
            }
        }
        assert!(compared >= 5, "seed {seed}: only {compared} arrivals to compare");
    }
}

/// The optimum is never worse than the straight constant-speed run to the
/// goal when that run is feasible (the grid's path alone can sit in a worse
/// basin where E_tot is near zero): the straight run's exposure is summed
/// here independently, at 10 m steps with the midpoint rule.
#[test]
fn the_optimum_is_no_worse_than_the_straight_run() {
    let mut checked = 0;
    // (seed, run): run 7 of seed 3 has a vehicle whose grid path alone cost 3 % more than its straight run.
    for (seed, run) in [(1, 0), (2, 0), (3, 7)] {
        let mut spec = ScenarioSpec::paper_default();
        spec.seed = seed;
        let w = World::build_with(&resolve(&spec, run).unwrap(), Arc::new(NoCurrent)).unwrap();
        let scene = w.reference_scene();
        for v in w.reference_vehicles() {
            let goal = v.goal.unwrap();
            let d = goal - v.start;
            let length = d.norm() - scene.goal_tolerance;
            if scene.obstacles.iter().any(|b| b.intersects_segment(v.start, goal)) {
                continue;
            }
            let steps = (length / 10.0).ceil() as usize;
            let ds = length / steps as f64;
            let straight: f64 = (0..steps)
                .map(|i| {
                    let s = (i as f64 + 0.5) * ds;
                    let q = v.start + d * (s / d.norm());
                    scene.network.total_energy_at(q, scene.t0 + s / v.speed).min(scene.exposure_cap) * ds
                })
                .sum();
            let o = vehicle_optimum(&scene, &v, ReferenceOptions::default()).unwrap();
            assert!(
                o.exposure_e_m <= straight * 1.001 + 1e-6,
                "seed {seed} run {run} vehicle {}: optimum {} > straight run {straight}",
                v.vehicle,
                o.exposure_e_m
            );
            checked += 1;
        }
    }
    assert!(checked >= 10, "only {checked} vehicles with a clear straight run");
}

/// One fixed sensor in the middle of S: the maximal breach path keeps the
/// distance to the nearer side, the least-exposure crossing runs along a far side.
#[test]
fn breach_of_a_single_sensor() {
    let text = r#"
        [region]
        width_km = 40.0
        height_km = 30.0
        [time]
        end_s = 3600.0
        [[sensors.list]]
        noise_sigma = 0.0
        path = { kind = "fixed", at_km = [20.0, 12.0] }
        [[vehicles.list]]
        start_km = [2.0, 2.0]
        goal_km = [4.0, 2.0]
    "#;
    let spec = ScenarioSpec::from_toml_str(text, "breach test").unwrap();
    let w = world(&spec);
    let r = analyse(&w.reference_scene(), Side::West, Side::East, 0.0, 250.0).unwrap();
    // Sensor 12 km from the south side, 18 km from the north side: the best crossing keeps 18 km.
    let d = r.breach_distance_m.expect("a network with sensors has a breach distance");
    assert!((d - 18_000.0).abs() <= 250.0, "{d}");
    // Along the north side: ∫ K / (d² + x²) dx over x ∈ [−20, 20] km with d = 18 km, K = 10, in E·m.
    let d: f64 = 18.0;
    let exact = 1000.0 * 10.0 / d * 2.0 * (20.0f64 / d).atan();
    assert!((r.least_exposure_e_m - exact).abs() / exact < 0.01, "{} vs {exact}", r.least_exposure_e_m);
    assert!((r.least_exposure_grid_e_m - r.least_exposure_e_m).abs() / exact < 0.01);
    assert!(r.least_exposure_path.iter().all(|q| q.y > 29_000.0), "the crossing hugs the north side");
}

/// `compare --optimal`: gaps of arrived vehicles, never a violation.
#[test]
fn compare_gaps_to_the_optimum() {
    let spec = ScenarioSpec::paper_default();
    let report = silentrun::experiment::compare(&spec, "default", 3, &|| {}).unwrap();
    let opt = silentrun::experiment::optimal_gaps(&spec, "default", &report, ReferenceOptions::default()).unwrap();
    assert_eq!(opt.optimum_e_m.len(), 3);
    assert!(opt.optimum_mean_e_m > 0.0);
    for g in &opt.strategies {
        assert_eq!(g.violations, 0, "{}", g.strategy);
        let arrived: usize = report
            .per_run
            .iter()
            .map(|r| r.outcomes.iter().find(|o| o.strategy == g.strategy).unwrap().fleet.arrivals)
            .sum();
        assert_eq!(g.arrived, arrived, "{}", g.strategy);
        if let Some(m) = g.mean_gap_percent {
            assert!(m > -2.75, "{}: {m}", g.strategy);
        }
        if g.strategy == guided::NAME {
            // Following the reference gets within 10 % of it.
            assert!(g.mean_gap_percent.is_some_and(|m| m < 10.0), "{g:?}");
        }
    }
    assert!(opt.to_markdown().contains("| minimum-energy |"));
}

/// The fixture's one run compared with minimum energy alone.
fn small_minimum_energy_compare() -> (ScenarioSpec, silentrun::experiment::CompareReport) {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/small.toml")).unwrap();
    let spec = ScenarioSpec::from_toml_str(&text, "small.toml").unwrap();
    let registry = Registry::builtin();
    let strategies = registry.strategies_named(&["minimum-energy".into()], "test").unwrap();
    let report = silentrun::experiment::compare_in(&registry, &spec, "small.toml", 1, &strategies, &|| {}).unwrap();
    (spec, report)
}

/// A vehicle below its reference's first bound makes the compare solve that
/// reference again at h/2; a vehicle still below the new bound is counted as
/// a violation (here one planted far below any bound, on the fixture).
#[test]
fn a_vehicle_below_the_bound_gets_its_reference_solved_again() {
    use silentrun::experiment::optimal_gaps;
    let (spec, mut report) = small_minimum_energy_compare();
    let options = ReferenceOptions { h: 1000.0, refine_sweeps: 2 };
    let honest = optimal_gaps(&spec, "small.toml", &report, options).unwrap();
    assert!(honest.refined.is_empty(), "nothing to refine: {:?}", honest.refined);
    assert_eq!(honest.strategies[0].violations, 0);
    let j = report.per_run[0].outcomes[0].vehicles.iter().position(|v| v.arrived).expect("an arrival");
    report.per_run[0].outcomes[0].vehicles[j].exposure_e_m = 0.1 * honest.lower_bound_e_m[0][j].unwrap();
    let planted = optimal_gaps(&spec, "small.toml", &report, options).unwrap();
    assert_eq!(planted.refined, vec![[0, j]]);
    assert_eq!(planted.refined_h_m, 500.0);
    assert!(planted.optimum_e_m[0][j].unwrap() <= honest.optimum_e_m[0][j].unwrap());
    assert_eq!(planted.strategies[0].violations, 1);
}

/// The free-end references are those of the vehicles that did not arrive:
/// a run whose vehicles all reached their goal has no free-end row; once one
/// of its vehicles is marked short of its goal, the run's tables are solved
/// and that vehicle is compared with them (outcomes planted on the fixture).
#[test]
fn free_end_references_are_solved_for_the_runs_with_a_vehicle_short_of_its_goal() {
    use silentrun::experiment::{optimal_gaps, optimal_ticks};
    let (spec, mut report) = small_minimum_energy_compare();
    // Planted outcomes (the references do not depend on them): first every vehicle arrived.
    for v in &mut report.per_run[0].outcomes[0].vehicles {
        v.arrived = true;
    }
    let n = report.per_run[0].outcomes[0].vehicles.len();
    let options = ReferenceOptions { h: 1000.0, refine_sweeps: 2 };
    let all_arrived = optimal_gaps(&spec, "small.toml", &report, options).unwrap();
    assert!(all_arrived.free_end_e_m[0].is_empty(), "{:?}", all_arrived.free_end_e_m);
    assert_eq!(all_arrived.strategies[0].not_arrived, 0);
    assert_eq!(optimal_ticks(&report), n);
    report.per_run[0].outcomes[0].vehicles[0].arrived = false;
    let one_short = optimal_gaps(&spec, "small.toml", &report, options).unwrap();
    assert_eq!(optimal_ticks(&report), n + 1);
    assert_eq!(one_short.free_end_e_m[0].len(), n, "every vehicle of the run has its free-end value");
    assert!(one_short.free_end_e_m[0][0].is_some_and(|e| e > 0.0), "{:?}", one_short.free_end_e_m);
    assert_eq!(one_short.strategies[0].not_arrived, 1);
    assert!(one_short.strategies[0].free_end_gap_percent.is_some());
    // The goal-reaching references do not depend on it.
    assert_eq!(one_short.optimum_e_m, all_arrived.optimum_e_m);
}
