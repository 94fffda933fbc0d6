//! The simulation loop.

use super::{Recorder, TrajectoryRow, World};
use crate::geometry::{ConvexPolygon, Vec2};
use crate::metrics::{FleetMetrics, Outcome, VehicleMetrics};
use crate::planner::guided::{self, PathGuide, PlanContext};
use crate::planner::{LocalMinimumMonitor, Planner, Strategy};
use crate::potential::Situation;
use crate::rng::{Purpose, stream};
use crate::scenario::VehicleKind;
use crate::vehicle::remus100::{Remus100, Remus100Params};
use crate::vehicle::{Command, KinematicVehicle, VehicleModel};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

/// Metrics of one simulated run.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RunOutcome {
    /// The strategy that steered the fleet.
    pub strategy: Strategy,
    /// Per vehicle.
    pub vehicles: Vec<VehicleMetrics>,
    /// Fleet totals.
    pub fleet: FleetMetrics,
}

/// Runs `strategy` on `world` with the scenario's vehicle model; `run`
/// selects the random streams of the sensor noise and of the escapes.
pub fn simulate(world: &World, strategy: Strategy, run: u64, recorder: &mut dyn Recorder) -> RunOutcome {
    match world.vehicle_kind {
        VehicleKind::Kinematic => {
            let models: Vec<KinematicVehicle> =
                world.vehicles.iter().map(|v| KinematicVehicle { max_turn_rate: v.max_turn_rate }).collect();
            simulate_with(world, &models, strategy, run, recorder)
        }
        VehicleKind::Remus100 => {
            // The turn rate comes from the dynamics; max_turn_rate_deg_s does not apply.
            let params = Remus100Params { sub_step_s: world.sub_step, ..Remus100Params::default() };
            let models = vec![Remus100::new(params); world.vehicles.len()];
            simulate_with(world, &models, strategy, run, recorder)
        }
    }
}

/// Per-vehicle bookkeeping during a run.
struct Track<S> {
    state: S,
    planner: Planner,
    monitor: LocalMinimumMonitor,
    noise_rng: ChaCha8Rng,
    escape_rng: ChaCha8Rng,
    known: Vec<ConvexPolygon>,
    known_ids: Vec<bool>,
    /// Guided vehicles: the path followed, and how many obstacles it was planned over.
    guide: Option<PathGuide>,
    planned_over: Option<usize>,
    active: bool,
    exposure: f64,
    power: f64,
    path_length: f64,
    detection_time: Option<f64>,
    arrival_time: Option<f64>,
    min_separation: Option<f64>,
    min_clearance: Option<f64>,
    collisions: usize,
    obstacle_entries: usize,
    boundary_exits: usize,
    inside_obstacle: Vec<bool>,
    outside_region: bool,
    command: f64,
    e_tot: f64,
    e_noisy: f64,
    current: Vec2,
    detected_now: bool,
    escaping: bool,
    saturated_s: f64,
}

/// Runs `strategy` on `world` with one vehicle model per vehicle.
pub fn simulate_with<M: VehicleModel>(
    world: &World,
    models: &[M],
    strategy: Strategy,
    run: u64,
    recorder: &mut dyn Recorder,
) -> RunOutcome {
    assert_eq!(models.len(), world.vehicles.len(), "one vehicle model per vehicle");
    let seed = world.spec.seed;
    let dt = world.dt;
    let n = world.vehicles.len();
    let mut tracks: Vec<Track<M::State>> = world
        .vehicles
        .iter()
        .zip(models)
        .enumerate()
        .map(|(j, (v, m))| Track {
            state: m.initial_state(v.start, v.course.y.atan2(v.course.x)),
            planner: Planner::new(strategy, &world.planner, world.region, v.goal.is_some(), v.course),
            monitor: LocalMinimumMonitor::new(world.planner.local_minima.clone(), v.speed),
            noise_rng: stream(seed, run, Purpose::SensorNoise, j as u64),
            escape_rng: stream(seed, run, Purpose::Escape, j as u64),
            known: Vec::new(),
            known_ids: vec![false; world.obstacles.len()],
            guide: None,
            planned_over: None,
            active: true,
            exposure: 0.0,
            power: 0.0,
            path_length: 0.0,
            detection_time: None,
            arrival_time: None,
            min_separation: None,
            min_clearance: None,
            collisions: 0,
            obstacle_entries: 0,
            boundary_exits: 0,
            inside_obstacle: vec![false; world.obstacles.len()],
            outside_region: false,
            command: 0.0,
            e_tot: 0.0,
            e_noisy: 0.0,
            current: Vec2::zeros(),
            detected_now: false,
            escaping: false,
            saturated_s: 0.0,
        })
        .collect();
    for (j, tr) in tracks.iter_mut().enumerate() {
        let q = models[j].position(&tr.state);
        observe_clearance(world, tr, q);
    }
    let mut colliding = vec![vec![false; n]; n];
    let mut snapshot = world.network.snapshot(world.t0);
    let mut positions = vec![Vec2::zeros(); n];
    let mut others: Vec<Vec2> = Vec::with_capacity(n);
    let sigma = snapshot.total_noise_sigma;
    let guided_spec = &world.planner.guided;
    let (lookahead, window) = guided::carrot_distances(guided_spec);

    for k in 0..world.steps {
        let t = world.t0 + k as f64 * dt;
        world.network.snapshot_into(t, &mut snapshot);
        for (j, tr) in tracks.iter().enumerate() {
            positions[j] = models[j].position(&tr.state);
        }
        // Sense, plan and measure at t_k (synchronously: every vehicle sees the others at t_k).
        for j in 0..n {
            if !tracks[j].active {
                continue;
            }
            let q = positions[j];
            others.clear();
            others.extend((0..n).filter(|&i| i != j && tracks[i].active).map(|i| positions[i]));
            let setup = &world.vehicles[j];
            let tr = &mut tracks[j];
            for (i, o) in world.obstacles.iter().enumerate() {
                if !tr.known_ids[i] && o.distance(q) <= world.sensing_range {
                    tr.known_ids[i] = true;
                    tr.known.push(o.clone());
                }
            }
            tr.current = world.current.velocity(q, t);
            // A guided vehicle (re)plans when it knows of more obstacles than
            // its plan avoids, and is pulled towards the carrot on its path.
            let mut target = setup.goal;
            let mut left = setup.goal.map(|g| (g - q).norm());
            if let (Strategy::Guided, Some(goal)) = (strategy, setup.goal) {
                if tr.planned_over != Some(tr.known.len()) {
                    let ctx = PlanContext {
                        network: &world.network,
                        region: world.region,
                        exposure_cap: world.exposure_cap,
                        speed: setup.speed,
                        t_max: world.t_final(),
                        goal_tolerance: world.goal_tolerance,
                        threshold: world.threshold,
                        noise_sigma: sigma,
                    };
                    tr.guide = guided::plan(&ctx, guided_spec, q, t, goal, &tr.known);
                    tr.planned_over = Some(tr.known.len());
                }
                if let Some(g) = tr.guide.as_mut() {
                    target = Some(g.carrot(q, window, lookahead));
                    left = Some(g.remaining());
                }
            }
            let situation = Situation {
                t,
                sensors: &snapshot,
                known_obstacles: &tr.known,
                others: &others,
                goal: target,
                current: tr.current,
            };
            tr.escaping = tr.monitor.escape.is_some();
            let force = tr.planner.force(q, &situation, tr.escaping) + tr.monitor.escape_force(dt, &mut tr.escape_rng);
            let heading = models[j].heading(&tr.state);
            tr.command = if force.norm_squared() > 0.0 { force.y.atan2(force.x) } else { heading };
            let verdict = tr.monitor.observe(t, q, left, tr.command);
            let towards = match target {
                Some(g) => Some((g - q).y.atan2((g - q).x)),
                None => Some(setup.course.y.atan2(setup.course.x)),
            };
            tr.monitor.react(verdict, towards, &mut tr.escape_rng);

            tr.e_tot = snapshot.total_energy(q);
            let z: f64 = tr.noise_rng.sample(StandardNormal);
            tr.e_noisy = tr.e_tot + sigma * z;
            tr.detected_now = tr.detection_time.is_none() && tr.e_noisy >= world.threshold;
            if tr.detected_now {
                tr.detection_time = Some(t);
            }
        }
        // Move and accumulate over [t_k, t_{k+1}].
        for j in 0..n {
            let tr = &mut tracks[j];
            if !tr.active {
                continue;
            }
            let q0 = positions[j];
            let heading0 = models[j].heading(&tr.state);
            let telemetry = models[j].telemetry(&tr.state);
            let cmd = Command { heading: tr.command, ground_speed: world.vehicles[j].speed };
            models[j].step(&mut tr.state, cmd, world.current.as_ref(), t, dt);
            if let Some(after) = models[j].telemetry(&tr.state) {
                tr.saturated_s += after.saturated_s;
            }
            let q1 = models[j].position(&tr.state);
            let dq = q1 - q0;
            let ds = dq.norm();
            let velocity = dq / dt;
            tr.exposure += tr.e_tot.min(world.exposure_cap) * ds;
            tr.power += (velocity - tr.current).norm_squared() * dt;
            tr.path_length += ds;
            recorder.record(&TrajectoryRow {
                t,
                vehicle: j,
                position: q0,
                heading: heading0,
                velocity,
                current: tr.current,
                e_tot: tr.e_tot,
                e_noisy: tr.e_noisy,
                detection: tr.detected_now,
                escaping: tr.escaping,
                known_obstacles: tr.known.len(),
                moving: true,
                telemetry,
            });
            for (i, o) in world.obstacles.iter().enumerate() {
                let entered =
                    o.distance_lower_bound(q0).min(o.distance_lower_bound(q1)) <= ds && o.intersects_segment(q0, q1);
                if entered && !tr.inside_obstacle[i] {
                    tr.obstacle_entries += 1;
                }
                tr.inside_obstacle[i] = entered && o.contains(q1);
            }
            observe_clearance(world, tr, q1);
            let outside = !world.region.contains(q1);
            if outside && !tr.outside_region {
                tr.boundary_exits += 1;
            }
            tr.outside_region = outside;
            positions[j] = q1;
        }
        // Separations at t_{k+1}, among vehicles still under way.
        for a in 0..n {
            for b in a + 1..n {
                if !(tracks[a].active && tracks[b].active) {
                    continue;
                }
                let d = (positions[a] - positions[b]).norm();
                for j in [a, b] {
                    let m = &mut tracks[j].min_separation;
                    *m = Some(m.map_or(d, |x: f64| x.min(d)));
                }
                let now = d < world.collision_distance;
                if now && !colliding[a][b] {
                    tracks[a].collisions += 1;
                    tracks[b].collisions += 1;
                }
                colliding[a][b] = now;
            }
        }
        // Arrivals at t_{k+1}: the vehicle stops and is recovered (it no longer repels or collides).
        let t1 = t + dt;
        for j in 0..n {
            let tr = &mut tracks[j];
            if let (true, Some(g)) = (tr.active, world.vehicles[j].goal) {
                if (positions[j] - g).norm() <= world.goal_tolerance {
                    tr.active = false;
                    tr.arrival_time = Some(t1);
                    let last = (positions[j], models[j].heading(&tr.state), models[j].telemetry(&tr.state));
                    final_row(world, recorder, j, t1, last, tr.known.len());
                }
            }
        }
    }
    let tf = world.t_final();
    for (j, tr) in tracks.iter().enumerate() {
        if tr.active {
            let last = (models[j].position(&tr.state), models[j].heading(&tr.state), models[j].telemetry(&tr.state));
            final_row(world, recorder, j, tf, last, tr.known.len());
        }
    }

    let vehicles: Vec<VehicleMetrics> = tracks
        .iter()
        .enumerate()
        .map(|(j, tr)| {
            let setup = &world.vehicles[j];
            let q = models[j].position(&tr.state);
            let goal_distance = setup.goal.map(|g| (q - g).norm());
            let outcome = match (tr.arrival_time, goal_distance) {
                (Some(_), _) => Outcome::Arrived,
                (None, None) => Outcome::NoGoal,
                (None, Some(d)) => Outcome::TimeLimit {
                    reason: if tr.monitor.gave_up {
                        format!(
                            "stuck in a local minimum: {} random-walk escapes used up; {:.2} km from the goal at tf",
                            tr.monitor.escapes,
                            d / 1000.0
                        )
                    } else {
                        format!("tf reached {:.2} km from the goal", d / 1000.0)
                    },
                },
            };
            VehicleMetrics {
                vehicle: j,
                exposure_e_m: tr.exposure,
                power_m2_per_s: tr.power,
                detected: tr.detection_time.is_some(),
                detection_time_s: tr.detection_time,
                path_length_m: tr.path_length,
                arrived: tr.arrival_time.is_some(),
                arrival_time_s: tr.arrival_time,
                time_under_way_s: tr.arrival_time.unwrap_or(tf) - world.t0,
                final_goal_distance_m: goal_distance,
                outcome,
                min_separation_m: tr.min_separation,
                min_obstacle_clearance_m: tr.min_clearance,
                collisions: tr.collisions,
                obstacle_entries: tr.obstacle_entries,
                boundary_exits: tr.boundary_exits,
                local_minimum_escapes: tr.monitor.escapes,
                gave_up_escaping: tr.monitor.gave_up,
                propeller_saturated_s: tr.saturated_s,
            }
        })
        .collect();
    let fleet = FleetMetrics::from_vehicles(&vehicles);
    RunOutcome { strategy, vehicles, fleet }
}

fn observe_clearance<S>(world: &World, tr: &mut Track<S>, q: Vec2) {
    for o in &world.obstacles {
        if tr.min_clearance.is_some_and(|c| o.distance_lower_bound(q) >= c) {
            continue;
        }
        let d = o.distance(q);
        tr.min_clearance = Some(tr.min_clearance.map_or(d, |c| c.min(d)));
    }
}

/// A vehicle's last row: position, heading and telemetry at its final time.
type LastState = (Vec2, f64, Option<crate::vehicle::Telemetry>);

fn final_row(world: &World, recorder: &mut dyn Recorder, j: usize, t: f64, last: LastState, known: usize) {
    let (q, heading, telemetry) = last;
    let e = world.network.snapshot(t).total_energy(q);
    recorder.record(&TrajectoryRow {
        t,
        vehicle: j,
        position: q,
        heading,
        velocity: Vec2::zeros(),
        current: world.current.velocity(q, t),
        e_tot: e,
        e_noisy: f64::NAN,
        detection: false,
        escaping: false,
        known_obstacles: known,
        moving: false,
        telemetry,
    });
}
