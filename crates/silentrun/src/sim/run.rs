//! The simulation loop: the fleet steps synchronously at the planner step ts.

use super::World;
use super::metrics::MetricsObserver;
use super::observer::{Detected, Escaped, Moved, Observer, Sensed, Steered, Stepped, Stopped};
use super::vehicle_grid::VehicleGrid;
use crate::error::{Error, FieldError, Result};
use crate::geometry::{ConvexPolygon, Vec2};
use crate::metrics::{FleetMetrics, VehicleMetrics};
use crate::planner::{Steer, Steering, Strategy};
use crate::potential::{SensorReading, Situation};
use crate::rng::Purpose;
use crate::sensors::SensorSnapshot;
use crate::vehicle::{Command, Telemetry, Vehicle};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

/// Metrics of one simulated run.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct RunOutcome {
    /// The strategy that steered the fleet.
    pub strategy: String,
    /// Per vehicle.
    pub vehicles: Vec<VehicleMetrics>,
    /// Fleet totals.
    pub fleet: FleetMetrics,
}

/// One vehicle during a run: its dynamics, its steering, what it knows and
/// what it measured and commanded at the present step.
#[derive(Debug)]
struct Craft<'w> {
    vehicle: Box<dyn Vehicle>,
    steering: Box<dyn Steering + 'w>,
    /// The vehicle's stream of sensor noise.
    noise: ChaCha8Rng,
    /// Obstacles sensed so far (eq. 13's B(t)), in the order they were sensed.
    known: Vec<ConvexPolygon>,
    known_ids: Vec<bool>,
    under_way: bool,
    detected: bool,
    /// The vehicle's position, heading and telemetry now, read once a step,
    /// after its move (a dynamic model's heading is an `atan2` of its ground
    /// velocity), for the sensing, the steering, the move's record and the stop.
    position: Vec2,
    heading: f64,
    telemetry: Option<Telemetry>,
    // The present step's command and measurement.
    steer: Steer,
    current: Vec2,
    /// The current the planner believed at the same point and time.
    believed: Vec2,
    e_tot: f64,
    e_noisy: f64,
    detected_now: bool,
}

/// Runs `strategy` on `world` with the world's vehicle model; `run`
/// selects the random streams of the sensor noise and of the steering.
/// `observer` sees every event (see [`Observer`]); the metrics are
/// accumulated by an observer of their own.
///
/// Fails, naming the setting to change, when a vehicle's integration
/// diverges or a position stops being finite: no NaN reaches a metric.
pub fn simulate(world: &World, strategy: &dyn Strategy, run: u64, observer: &mut dyn Observer) -> Result<RunOutcome> {
    let mut crafts = launch(world, strategy, run);
    let mut positions: Vec<Vec2> = crafts.iter().map(|c| c.position).collect();
    let mut metrics = MetricsObserver::new(world);
    let mut obs = (&mut metrics, observer);
    obs.started(world, &positions);
    let mut snapshot = world.network.snapshot(world.t0);
    let mut others = Vec::new();
    let mut under_way = vec![true; crafts.len()];
    // The other vehicles a steering reads are those within the vehicle
    // repulsion's range (the only term that reads them, and it is zero
    // beyond): found through a grid, O(m) per step for the fleet.
    let range = crate::units::km_to_m(world.planner.vehicle_repulsion.rho0_km);
    let mut grid = VehicleGrid::default();
    let mut scratch = Vec::new();
    for k in 0..world.steps {
        let t = world.t0 + k as f64 * world.dt;
        world.network.snapshot_into(t, &mut snapshot);
        grid.rebuild(&positions, &under_way, range);
        // Sense, steer and measure at t_k (synchronously: every vehicle sees the others at t_k).
        for j in (0..crafts.len()).filter(|&j| under_way[j]) {
            grid.neighbours_into(j, &positions, range, &mut others, &mut scratch);
            sense_and_steer(world, &mut crafts[j], j, t, &snapshot, &others, &mut obs);
        }
        for (j, craft) in crafts.iter_mut().enumerate().filter(|(_, c)| c.under_way) {
            positions[j] = move_craft(world, craft, j, t, &mut obs)?;
        }
        obs.stepped(&Stepped { t: t + world.dt, positions: &positions, under_way: &under_way });
        arrivals(world, &mut crafts, t + world.dt, &mut snapshot, &mut obs);
        under_way.iter_mut().zip(&crafts).for_each(|(u, c)| *u = c.under_way);
        if obs.done() {
            break;
        }
    }
    // The step's snapshot, taken again at tf, for every vehicle still under
    // way (not a snapshot each, nor a second one: a snapshot costs O(n) in
    // time and memory).
    if crafts.iter().any(|c| c.under_way) {
        world.network.snapshot_into(world.t_final(), &mut snapshot);
        for (j, craft) in crafts.iter().enumerate().filter(|(_, c)| c.under_way) {
            obs.stopped(&stop(world, craft, j, &snapshot, false));
        }
    }
    let escapes: Vec<_> = crafts.iter().map(|c| c.steering.escapes()).collect();
    let vehicles = metrics.finish(&escapes);
    let fleet = FleetMetrics::from_vehicles(&vehicles);
    Ok(RunOutcome { strategy: strategy.name().to_string(), vehicles, fleet })
}

/// Every vehicle at its start, with its steering and its noise stream.
fn launch<'w>(world: &'w World, strategy: &dyn Strategy, run: u64) -> Vec<Craft<'w>> {
    (0..world.vehicles.len())
        .map(|j| {
            let setup = world.steering_setup(j, run);
            let vehicle = world.vehicle_model.build(&world.vehicle_init(j));
            Craft {
                position: vehicle.position(),
                heading: vehicle.heading(),
                telemetry: vehicle.telemetry(),
                vehicle,
                steering: strategy.steering(&setup),
                noise: setup.rng(Purpose::SensorNoise),
                known: Vec::new(),
                known_ids: vec![false; world.obstacles.len()],
                under_way: true,
                detected: false,
                steer: Steer { force: Vec2::zeros(), heading: 0.0, escaping: false, escape_started: false },
                current: Vec2::zeros(),
                believed: Vec2::zeros(),
                e_tot: 0.0,
                e_noisy: 0.0,
                detected_now: false,
            }
        })
        .collect()
}

/// Vehicle `j` senses the obstacles in range, steers, and is measured by the network at `t`.
fn sense_and_steer(
    world: &World,
    craft: &mut Craft<'_>,
    j: usize,
    t: f64,
    snapshot: &SensorSnapshot<'_>,
    others: &[Vec2],
    obs: &mut dyn Observer,
) {
    let q = craft.position;
    for (i, o) in world.obstacles.iter().enumerate() {
        // The bounding box's distance first: the exact one only for obstacles that may be in range.
        if !craft.known_ids[i] && o.may_be_within(q, world.sensing_range) && o.distance(q) <= world.sensing_range {
            craft.known_ids[i] = true;
            craft.known.push(o.clone());
            obs.sensed(&Sensed { t, vehicle: j, obstacle: i });
        }
    }
    craft.current = world.current.velocity(q, t);
    // The planner reads what it believes; the vehicle moves in the truth.
    craft.believed = match &world.planning_current {
        Some(belief) => belief.velocity(q, t),
        None => craft.current,
    };
    // One sum over the network: the exposure term's slope and the network's measurement.
    let (e_tot, gradient_per_m) = snapshot.total_energy_and_gradient(q);
    let situation = Situation {
        t,
        sensors: snapshot,
        known_obstacles: &craft.known,
        others,
        goal: world.vehicles[j].goal,
        current: craft.believed,
        reading: Some(SensorReading { at: q, e_tot, gradient_per_m }),
    };
    craft.steer = craft.steering.steer(q, craft.heading, &situation);
    let steering: &dyn Steering = craft.steering.as_ref();
    obs.steered(&Steered { t, vehicle: j, position: q, steer: craft.steer, steering, situation: &situation });
    if craft.steer.escape_started {
        obs.escaped(&Escaped { t, vehicle: j });
    }
    craft.e_tot = e_tot;
    let z: f64 = craft.noise.sample(StandardNormal);
    craft.e_noisy = craft.e_tot + snapshot.total_noise_sigma * z;
    craft.detected_now = !craft.detected && craft.e_noisy >= world.threshold;
    if craft.detected_now {
        craft.detected = true;
        obs.detected(&Detected { t, vehicle: j, e_noisy: craft.e_noisy });
    }
}

/// Moves vehicle `j` over [t, t + ts] under its command; returns its new
/// position, or the error of a vehicle whose integration diverged.
fn move_craft(world: &World, craft: &mut Craft<'_>, j: usize, t: f64, obs: &mut dyn Observer) -> Result<Vec2> {
    let (from, heading) = (craft.position, craft.heading);
    let telemetry = craft.telemetry;
    let command = Command { heading: craft.steer.heading, ground_speed: world.vehicles[j].speed };
    craft.vehicle.step_believing(command, world.current.as_ref(), world.believed_current(), t, world.dt);
    let to = craft.vehicle.position();
    (craft.position, craft.heading, craft.telemetry) = (to, craft.vehicle.heading(), craft.vehicle.telemetry());
    let fault = craft.vehicle.diverged().or_else(|| {
        (!(to.x.is_finite() && to.y.is_finite() && craft.heading.is_finite())).then(|| {
            FieldError::new(
                "vehicles.vehicle",
                format!("the `{}` model gave a non-finite position or heading", world.vehicle_model.name()),
                "check the model's settings (for dynamic models, a smaller vehicles.sub_step_s)",
            )
        })
    });
    if let Some(mut error) = fault {
        error.problem = format!("vehicle {j}, step from t = {t} s: {}", error.problem);
        return Err(Error::Invalid { file: world.file.clone(), error });
    }
    obs.moved(&Moved {
        t,
        dt: world.dt,
        vehicle: j,
        from,
        to,
        heading,
        velocity: (to - from) / world.dt,
        current: craft.current,
        believed_current: craft.believed,
        commanded_course: command.heading,
        commanded_speed: command.ground_speed,
        e_tot: craft.e_tot,
        e_noisy: craft.e_noisy,
        detected: craft.detected_now,
        escaping: craft.steer.escaping,
        known_obstacles: craft.known.len(),
        telemetry,
        saturated_s: craft.telemetry.map_or(0.0, |after| after.saturated_s),
    });
    Ok(to)
}

/// Vehicles within the goal tolerance at `t` (= t_{k+1}) stop and are
/// recovered: they no longer repel or collide. `snapshot` (the step's, no
/// longer needed) is taken again at `t` for them, once, if any arrives.
fn arrivals<'w>(
    world: &'w World,
    crafts: &mut [Craft<'_>],
    t: f64,
    snapshot: &mut SensorSnapshot<'w>,
    obs: &mut dyn Observer,
) {
    let mut refreshed = false;
    for (j, craft) in crafts.iter_mut().enumerate() {
        let Some(goal) = world.vehicles[j].goal else { continue };
        if craft.under_way && (craft.position - goal).norm() <= world.goal_tolerance {
            craft.under_way = false;
            if !refreshed {
                world.network.snapshot_into(t, snapshot);
                refreshed = true;
            }
            obs.stopped(&stop(world, craft, j, snapshot, true));
        }
    }
}

/// The stop of vehicle `j` at the time of `snapshot`: its final state and what it would measure there.
fn stop(world: &World, craft: &Craft<'_>, j: usize, snapshot: &SensorSnapshot<'_>, arrived: bool) -> Stopped {
    let q = craft.position;
    let t = snapshot.time();
    Stopped {
        t,
        vehicle: j,
        arrived,
        position: q,
        heading: craft.heading,
        telemetry: craft.telemetry,
        e_tot: snapshot.total_energy(q),
        current: world.current.velocity(q, t),
        known_obstacles: craft.known.len(),
    }
}
