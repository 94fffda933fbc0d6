//! What the figures draw is what the vehicle follows: the potential a run
//! folder gives for a vehicle at a time (its steering's own terms, from a
//! re-run of the simulation) yields, at the vehicle's position, the force
//! the simulator commanded there.

use silentrun::geometry::Vec2;
use silentrun::output::RunOutput;
use silentrun::planner::Strategy;
use silentrun::planner::guided::Guided;
use silentrun::planner::potential_field::PotentialField;
use silentrun::potential::{Situation, TermKind};
use silentrun::scenario::{ScenarioSpec, resolve_named};
use silentrun::sim::{Observer, Steered, TrajectoryLog, World, simulate};
use std::sync::Arc;

/// Vehicle 0 at its first planner step at or after `after` that no escape
/// steers (escapes add a random pull that is not part of U).
struct Probe {
    after: f64,
    seen: Option<Seen>,
}

/// What the simulator did at that step.
#[derive(Debug, Clone, Copy)]
struct Seen {
    t: f64,
    position: Vec2,
    force: Vec2,
    current: Vec2,
}

impl Observer for Probe {
    fn steered(&mut self, e: &Steered<'_>) {
        if e.vehicle == 0 && e.t >= self.after && !e.steer.escaping && self.seen.is_none() {
            let seen = Seen { t: e.t, position: e.position, force: e.steer.force, current: e.situation.current };
            self.seen = Some(seen);
        }
    }
}

/// Runs `strategy` on the small scenario; returns the run folder in memory and
/// what vehicle 0's steering did at its first step at or after `after` without an escape.
fn run_with(strategy: Arc<dyn Strategy>, after: f64) -> (RunOutput, Seen) {
    let spec = ScenarioSpec::from_toml_str(include_str!("fixtures/small.toml"), "small.toml").unwrap();
    let world = World::build(&resolve_named(&spec, 0, "small.toml").unwrap()).unwrap();
    let mut probe = Probe { after, seen: None };
    let mut log = TrajectoryLog::default();
    let out = simulate(&world, strategy.as_ref(), 0, &mut (&mut probe, &mut log)).unwrap();
    let run = RunOutput::from_simulation(world, strategy, &log.rows, &out, "small.toml", 0).unwrap();
    (run, probe.seen.expect("vehicle 0 was steered without an escape"))
}

/// −∇U of the potential the folder gives for vehicle 0 at `t`, at `q`, with
/// the obstacles it knew and the other vehicles as saved (what the figure samples).
fn figure_force(run: &RunOutput, t: f64, q: Vec2) -> (Vec2, Vec<TermKind>) {
    let u = run.steering_potentials(0, &[t]).unwrap().remove(0);
    let w = &run.world;
    let snapshot = w.network.snapshot(t);
    let known: Vec<_> = run.known_obstacles_at(0, t).unwrap().into_iter().map(|i| w.obstacles[i].clone()).collect();
    let others = run.others_at(0, t);
    let s = Situation {
        t,
        sensors: &snapshot,
        known_obstacles: &known,
        others: &others,
        goal: w.vehicles[0].goal,
        current: Vec2::zeros(),
        reading: None,
    };
    (u.force(q, &s, false), u.terms().iter().map(|t| t.kind()).collect())
}

fn close(a: Vec2, b: Vec2) -> bool {
    // Positions are saved to the millimetre: the forces agree to about 1e-6 of their size.
    (a - b).norm() <= 1e-6 * a.norm().max(b.norm()).max(1e-9)
}

#[test]
fn the_guided_map_shows_the_carrot_it_follows_and_its_force() {
    for after in [120.0, 600.0, 1500.0] {
        let (run, Seen { t, position: q, force, .. }) = run_with(Arc::new(Guided), after);
        let (figure, kinds) = figure_force(&run, t, q);
        assert!(kinds.contains(&TermKind::Attraction("carrot attraction")), "{kinds:?}");
        assert!(!kinds.contains(&TermKind::Attraction("goal attraction")), "{kinds:?}");
        assert!(close(figure, force), "t = {t}: figure {figure:?} vs simulator {force:?}");
    }
}

#[test]
fn the_potential_field_map_is_its_force_less_the_current_term() {
    let (run, Seen { t, position: q, force, current }) = run_with(Arc::new(PotentialField), 900.0);
    let (figure, kinds) = figure_force(&run, t, q);
    assert!(kinds.contains(&TermKind::Exposure { weight: run.world.planner.w_exposure }), "{kinds:?}");
    // The current-following force w_E'·υ is not a gradient: the map leaves it out.
    let w_current = run.world.planner.w_current;
    assert!(close(figure + w_current * current, force), "figure {figure:?} + current vs simulator {force:?}");
}
