//! A strategy and a vehicle model defined outside the library, through its
//! public traits only: registered once, they run in the simulator, appear in
//! `compare`, and are drawn by the figures like the built-in ones.

use silentrun::currents::CurrentField;
use silentrun::experiment::compare_in;
use silentrun::figures::{FigureKind, FigureOptions, ImageFormat, render_compare, render_run};
use silentrun::geometry::Vec2;
use silentrun::output::{CompareOutput, RunOutput};
use silentrun::planner::{Steer, Steering, SteeringSetup, Strategy, safety_terms};
use silentrun::potential::{Potential, PotentialTerm, Situation, TermKind};
use silentrun::registry::Registry;
use silentrun::scenario::{ScenarioSpec, resolve_named};
use silentrun::sim::{Moved, Observer, Steered, TrajectoryLog, World, simulate};
use silentrun::vehicle::{Command, Vehicle, VehicleInit, VehicleModel};
use std::sync::Arc;

/// A constant pull straight at the goal: U = gain · ρ_goal (km).
#[derive(Debug, Clone, Copy)]
struct BeeLinePull {
    gain: f64,
}

impl PotentialTerm for BeeLinePull {
    fn value(&self, q: Vec2, s: &Situation<'_>) -> f64 {
        s.goal.map_or(0.0, |g| self.gain * (q - g).norm() / 1000.0)
    }
    fn gradient(&self, q: Vec2, s: &Situation<'_>) -> Vec2 {
        match s.goal {
            Some(g) if (q - g).norm() > 0.0 => self.gain * (q - g).normalize(),
            _ => Vec2::zeros(),
        }
    }
    fn kind(&self) -> TermKind {
        TermKind::Attraction("bee-line pull")
    }
}

/// The toy strategy: the built-in repulsion plus the bee-line pull, no escapes.
#[derive(Debug)]
struct BeeLine;

#[derive(Debug)]
struct BeeLineSteering {
    potential: Potential,
}

impl Strategy for BeeLine {
    fn name(&self) -> &str {
        "bee-line"
    }
    fn steering<'a>(&self, setup: &SteeringSetup<'a>) -> Box<dyn Steering + 'a> {
        let mut potential = safety_terms(setup);
        potential.push(BeeLinePull { gain: 30.0 });
        Box::new(BeeLineSteering { potential })
    }
}

impl Steering for BeeLineSteering {
    fn steer(&mut self, q: Vec2, heading: f64, s: &Situation<'_>) -> Steer {
        let force = self.potential.force(q, s, false);
        let heading = if force.norm() > 0.0 { force.y.atan2(force.x) } else { heading };
        Steer { force, heading, escaping: false, escape_started: false }
    }
    fn potential(&self) -> Potential {
        self.potential.clone()
    }
}

/// The toy vehicle model: turns at once to the commanded course (no turn-rate limit).
#[derive(Debug)]
struct Hovercraft;

#[derive(Debug)]
struct HovercraftVehicle {
    position: Vec2,
    heading: f64,
}

impl VehicleModel for Hovercraft {
    fn name(&self) -> &str {
        "hovercraft"
    }
    fn build(&self, init: &VehicleInit) -> Box<dyn Vehicle> {
        Box::new(HovercraftVehicle { position: init.position, heading: init.heading })
    }
}

impl Vehicle for HovercraftVehicle {
    fn step(&mut self, c: Command, _current: &dyn CurrentField, _t: f64, dt: f64) {
        self.heading = c.heading;
        self.position += Vec2::new(c.heading.cos(), c.heading.sin()) * c.ground_speed * dt;
    }
    fn position(&self) -> Vec2 {
        self.position
    }
    fn heading(&self) -> f64 {
        self.heading
    }
}

fn registry() -> Registry {
    Registry::builtin().with_strategy(Arc::new(BeeLine)).with_vehicle_model(Arc::new(Hovercraft))
}

fn hovercraft_scenario() -> ScenarioSpec {
    // Two hours: vehicle 1's goal is 11.7 km away, round the obstacle.
    let text = include_str!("fixtures/small.toml")
        .replace("end_s = 3600.0", "end_s = 7200.0")
        .replace("[currents]", "[vehicles]\nvehicle = \"hovercraft\"\n[planner]\nstrategy = \"bee-line\"\n[currents]");
    ScenarioSpec::from_toml_str_in(&text, "hovercraft.toml", &registry()).unwrap()
}

/// Checks that every step of a hovercraft goes exactly along the course just commanded, at 2 m/s.
#[derive(Default)]
struct TurnsAtOnce {
    commanded: Vec<f64>,
    steps: usize,
    worst: f64,
}

impl Observer for TurnsAtOnce {
    fn steered(&mut self, e: &Steered<'_>) {
        self.commanded.resize(self.commanded.len().max(e.vehicle + 1), 0.0);
        self.commanded[e.vehicle] = e.steer.heading;
    }
    fn moved(&mut self, e: &Moved) {
        let c = self.commanded[e.vehicle];
        let expected = Vec2::new(c.cos(), c.sin()) * 2.0;
        self.steps += 1;
        self.worst = self.worst.max((e.velocity - expected).norm());
    }
}

#[test]
fn a_strategy_and_a_vehicle_model_from_outside_run_compare_and_draw() {
    let registry = registry();
    let spec = hovercraft_scenario();
    let explicit = resolve_named(&spec, 0, "hovercraft.toml").unwrap();
    let s = explicit.spec();
    let current =
        silentrun::currents::build::build_current(&s.currents, &s.current_domain(), "hovercraft.toml", &mut |_| {})
            .unwrap();
    let world = World::build_in(&explicit, current.field.clone(), &registry).unwrap();
    assert_eq!(world.vehicle_model.name(), "hovercraft");
    let strategy = world.strategy_in(&registry).unwrap();
    assert_eq!(strategy.name(), "bee-line");

    // It runs in the simulator: the hovercraft keeps its speed and every vehicle arrives.
    let mut check = TurnsAtOnce::default();
    let mut log = TrajectoryLog::default();
    let out = simulate(&world, strategy.as_ref(), 0, &mut (&mut check, &mut log)).unwrap();
    assert!(check.steps > 100 && check.worst < 1e-9, "{} steps, speed error {}", check.steps, check.worst);
    assert_eq!(out.strategy, "bee-line");
    assert_eq!(out.fleet.arrivals, 2, "{:?}", out.vehicles);
    assert_eq!(out.fleet.obstacle_entries, 0);

    // It appears in compare, beside a built-in strategy.
    let both = registry.strategies_named(&["potential-field".into(), "bee-line".into()], "--strategies").unwrap();
    let report = compare_in(&registry, &spec, "hovercraft.toml", 2, &both, &|| {}).unwrap();
    assert_eq!(report.strategies, ["potential-field", "bee-line"]);
    assert_eq!(report.summary[1].strategy, "bee-line");
    assert_eq!(report.summary[1].arrivals.mean, 2.0);

    // The figures draw it: a run folder read back through the registry, and the comparison.
    let dir = tempfile::tempdir().unwrap();
    let run = RunOutput::from_simulation(world, strategy, &log.rows, &out, "hovercraft.toml", 0).unwrap();
    run.write(dir.path()).unwrap();
    let loaded = RunOutput::load_in(dir.path(), &registry).unwrap();
    let opts = FigureOptions {
        kinds: vec![FigureKind::Potential],
        times_s: Some(vec![600.0]),
        formats: vec![ImageFormat::Svg],
        ..FigureOptions::default()
    };
    let figures = render_run(&loaded, &opts).unwrap();
    let svg = String::from_utf8(figures[0].bytes.clone()).unwrap();
    assert!(svg.contains("bee-line pull") && svg.contains("strategy bee-line"), "the subtitle names the terms");
    let compare = CompareOutput::new(spec, report, None);
    let cmp = render_compare(&compare, &FigureOptions { formats: vec![ImageFormat::Svg], ..FigureOptions::default() })
        .unwrap();
    let svg = String::from_utf8(cmp[0].bytes.clone()).unwrap();
    assert!(svg.contains("\nbee\n") && svg.contains("\nline\n"), "the compare figure labels the toy strategy");
}

#[test]
fn unregistered_names_are_refused_with_the_registered_ones() {
    let text =
        include_str!("fixtures/small.toml").replace("[currents]", "[vehicles]\nvehicle = \"hovercraft\"\n[currents]");
    let err = ScenarioSpec::from_toml_str(&text, "hovercraft.toml").unwrap_err().to_string();
    assert!(
        err.contains("hovercraft.toml") && err.contains("vehicles.vehicle") && err.contains("kinematic, remus100"),
        "{err}"
    );
    // Built past the check (a registry that knows it), the world still refuses a model it cannot find.
    let spec = hovercraft_scenario();
    let explicit = resolve_named(&spec, 0, "hovercraft.toml").unwrap();
    let err = World::build(&explicit).unwrap_err().to_string();
    assert!(
        err.contains("hovercraft.toml") && err.contains("vehicles.vehicle") && err.contains("kinematic, remus100"),
        "{err}"
    );
    let mut builtin_model = spec.clone();
    builtin_model.vehicles.vehicle = "kinematic".into();
    let explicit = resolve_named(&builtin_model, 0, "hovercraft.toml").unwrap();
    let world = World::build(&explicit).unwrap();
    let err = world.strategy_in(&Registry::builtin()).unwrap_err().to_string();
    assert!(err.contains("planner.strategy") && err.contains("unknown strategy `bee-line`"), "{err}");
    assert!(err.contains("potential-field, minimum-energy, obstacle-avoidance, guided"), "{err}");
}
