//! The built-in bare-loop reference of `silentrun bench`: one potential-field
//! vehicle-step of the default scenario written as a plain scalar loop over
//! plain arrays — no traits, no observers, no allocation — so that every
//! throughput figure can be printed as a ratio to what this machine can do.
//!
//! It does the work a potential-field step must do, with the default's data:
//! obstacle sensing (bounding box, then the exact polygon distance), the
//! current (bilinear in space, linear in time, on the same 1 km lattice the
//! grid model uses), E_tot and its gradient over the 12 moving sensors (eq. 1–2),
//! goal attraction with its floor and deadline factor, repulsion from the
//! sensed obstacles, the nearest other vehicle and the sides of S (eq. 8–13),
//! the current-following force, `atan2` for the heading, a turn-limited arc
//! (`sin`/`cos`), the noisy measurement and detection, and the exposure and
//! power integrals. It is not a second implementation to trust: its only
//! output is a time (and a checksum that keeps the compiler from dropping work).

use rand::Rng;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use silentrun::geometry::Vec2;
use silentrun::sensors::SensorTrajectory;
use silentrun::sim::World;
use std::time::Instant;

/// What the loop reads, copied out of a [`World`] into plain arrays.
struct Plain {
    // Sensors: position at t = 0, velocity, gain for metres, exponent.
    sx: Vec<f64>,
    sy: Vec<f64>,
    svx: Vec<f64>,
    svy: Vec<f64>,
    sk: Vec<f64>,
    alpha: f64,
    noise_sigma: f64,
    threshold: f64,
    cap: f64,
    // Obstacles: vertices (counter-clockwise) and bounding boxes.
    polygons: Vec<Vec<[f64; 2]>>,
    boxes: Vec<[f64; 4]>,
    // The current on a lattice: origin, spacing, size, slices every `dt_c` s from t0.
    cur_u: Vec<f64>,
    cur_v: Vec<f64>,
    nx: usize,
    ny: usize,
    h: f64,
    dt_c: f64,
    slices: usize,
    // Fleet and mission.
    start: Vec<[f64; 2]>,
    goal: Vec<[f64; 2]>,
    speed: f64,
    turn: f64,
    t0: f64,
    dt: f64,
    steps: usize,
    width: f64,
    height: f64,
    // Planner weights, in the paper's km units.
    w_e: f64,
    w_c: f64,
    gain: f64,
    floor_km: f64,
    slack_km: f64,
    t_final: f64,
    sensing: f64,
    tolerance: f64,
    obstacle: (f64, f64),
    vehicle: (f64, f64),
    wall: (f64, f64),
}

impl Plain {
    fn of(w: &World) -> Option<Plain> {
        let (mut sx, mut sy, mut svx, mut svy, mut sk) = (vec![], vec![], vec![], vec![], vec![]);
        let mut alpha = 0.0;
        let mut noise = 0.0;
        for s in w.network.sensors() {
            let law = s.model.power_law()?;
            let (p0, v) = match &s.trajectory {
                SensorTrajectory::Fixed(p) => (*p, Vec2::zeros()),
                SensorTrajectory::Linear { origin, velocity, t_ref } => (origin - velocity * *t_ref, *velocity),
                SensorTrajectory::Waypoints(_) => return None,
            };
            alpha = law.alpha;
            noise += law.noise_sigma * law.noise_sigma;
            sx.push(p0.x);
            sy.push(p0.y);
            svx.push(v.x);
            svy.push(v.y);
            sk.push(law.k * 1000f64.powf(law.alpha));
        }
        let polygons: Vec<Vec<[f64; 2]>> =
            w.obstacles.iter().map(|o| o.vertices().iter().map(|v| [v.x, v.y]).collect()).collect();
        let boxes = polygons
            .iter()
            .map(|p| {
                let f = |i: usize, m: fn(f64, f64) -> f64, init: f64| p.iter().map(|v| v[i]).fold(init, m);
                [
                    f(0, f64::min, f64::INFINITY),
                    f(1, f64::min, f64::INFINITY),
                    f(0, f64::max, -1e300),
                    f(1, f64::max, -1e300),
                ]
            })
            .collect();
        let h = 1000.0;
        let (nx, ny) = ((w.region.width / h).ceil() as usize + 1, (w.region.height / h).ceil() as usize + 1);
        let dt_c = 3600.0;
        let t_final = w.t_final();
        let slices = ((t_final - w.t0) / dt_c).ceil() as usize + 1;
        let (mut cur_u, mut cur_v) = (Vec::new(), Vec::new());
        for k in 0..slices {
            for j in 0..ny {
                for i in 0..nx {
                    let c = w.current.velocity(Vec2::new(i as f64 * h, j as f64 * h), w.t0 + k as f64 * dt_c);
                    cur_u.push(c.x);
                    cur_v.push(c.y);
                }
            }
        }
        let p = &w.planner;
        let v0 = w.vehicles.first()?;
        Some(Plain {
            sx,
            sy,
            svx,
            svy,
            sk,
            alpha,
            noise_sigma: noise.sqrt(),
            threshold: w.threshold,
            cap: w.exposure_cap,
            polygons,
            boxes,
            cur_u,
            cur_v,
            nx,
            ny,
            h,
            dt_c,
            slices,
            start: w.vehicles.iter().map(|v| [v.start.x, v.start.y]).collect(),
            goal: w.vehicles.iter().map(|v| v.goal.map_or([v.start.x, v.start.y], |g| [g.x, g.y])).collect(),
            speed: v0.speed,
            turn: v0.max_turn_rate,
            t0: w.t0,
            dt: w.dt,
            steps: w.steps,
            width: w.region.width,
            height: w.region.height,
            w_e: p.w_exposure,
            w_c: p.w_current,
            gain: p.goal_gain,
            floor_km: p.potential_field.goal_pull_floor_km,
            slack_km: p.potential_field.deadline_slack_km,
            t_final,
            sensing: w.sensing_range,
            tolerance: w.goal_tolerance,
            obstacle: (p.obstacle_repulsion.eta, p.obstacle_repulsion.rho0_km),
            vehicle: (p.vehicle_repulsion.eta, p.vehicle_repulsion.rho0_km),
            wall: (p.boundary_repulsion.eta, p.boundary_repulsion.rho0_km),
        })
    }
}

/// dU/dρ of eq. 8 at ρ km.
#[inline(always)]
fn repulse(rho: f64, (eta, rho0): (f64, f64)) -> f64 {
    if rho > rho0 {
        return 0.0;
    }
    let r = rho.max(1e-9);
    -eta * (1.0 / r - 1.0 / rho0) / (r * r)
}

/// The closest boundary point of a convex polygon to (x, y), and whether (x, y) is inside.
#[inline(always)]
fn closest(poly: &[[f64; 2]], x: f64, y: f64) -> ([f64; 2], bool) {
    let n = poly.len();
    let (mut best, mut best_d2, mut inside) = ([0.0, 0.0], f64::INFINITY, true);
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
        let (px, py) = (x - a[0], y - a[1]);
        inside &= ex * py - ey * px >= 0.0;
        let s = ((px * ex + py * ey) / (ex * ex + ey * ey)).clamp(0.0, 1.0);
        let (cx, cy) = (a[0] + s * ex, a[1] + s * ey);
        let d2 = (x - cx) * (x - cx) + (y - cy) * (y - cy);
        if d2 < best_d2 {
            best_d2 = d2;
            best = [cx, cy];
        }
    }
    (best, inside)
}

/// Simulates the fleet once; returns (vehicle-steps done, checksum).
fn mission(p: &Plain, seed: u64) -> (u64, f64) {
    let m = p.start.len();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut qx, mut qy): (Vec<f64>, Vec<f64>) = p.start.iter().map(|s| (s[0], s[1])).unzip();
    let mut heading: Vec<f64> = (0..m).map(|j| (p.goal[j][1] - qy[j]).atan2(p.goal[j][0] - qx[j])).collect();
    let mut known = vec![false; m * p.polygons.len()];
    let mut under_way = vec![true; m];
    let mut detected = vec![false; m];
    let (mut exposure, mut power, mut done) = (0.0, 0.0, 0u64);
    let (mut sxt, mut syt) = (vec![0.0; p.sx.len()], vec![0.0; p.sx.len()]);
    let (mut nxs, mut nys) = (vec![0.0; m], vec![0.0; m]);
    for k in 0..p.steps {
        let t = p.t0 + k as f64 * p.dt;
        for i in 0..p.sx.len() {
            sxt[i] = p.sx[i] + p.svx[i] * t;
            syt[i] = p.sy[i] + p.svy[i] * t;
        }
        // Time slice and fraction of the current, once per step.
        let ft = ((t - p.t0) / p.dt_c).clamp(0.0, (p.slices - 1) as f64);
        let ks = (ft as usize).min(p.slices.saturating_sub(2));
        let wt = ft - ks as f64;
        for j in 0..m {
            if !under_way[j] {
                continue;
            }
            let (x, y) = (qx[j], qy[j]);
            // Sense obstacles.
            for (o, b) in p.boxes.iter().enumerate() {
                let (dx, dy) = ((b[0] - x).max(x - b[2]).max(0.0), (b[1] - y).max(y - b[3]).max(0.0));
                if !known[j * p.boxes.len() + o] && dx * dx + dy * dy <= p.sensing * p.sensing {
                    let (c, inside) = closest(&p.polygons[o], x, y);
                    let d = if inside { 0.0 } else { ((x - c[0]).powi(2) + (y - c[1]).powi(2)).sqrt() };
                    known[j * p.boxes.len() + o] = d <= p.sensing;
                }
            }
            // Current: bilinear in space, linear in time.
            let gx = (x / p.h).clamp(0.0, (p.nx - 1) as f64);
            let gy = (y / p.h).clamp(0.0, (p.ny - 1) as f64);
            let (i0, j0) = ((gx as usize).min(p.nx - 2), (gy as usize).min(p.ny - 2));
            let (fx, fy) = (gx - i0 as f64, gy - j0 as f64);
            let mut cur = [0.0; 2];
            for (slice, w) in [(ks, 1.0 - wt), (ks + 1, wt)] {
                let n = slice * p.nx * p.ny + j0 * p.nx + i0;
                for (c, a) in cur.iter_mut().zip([&p.cur_u, &p.cur_v]) {
                    let lo = a[n] * (1.0 - fx) + a[n + 1] * fx;
                    let hi = a[n + p.nx] * (1.0 - fx) + a[n + p.nx + 1] * fx;
                    *c += w * (lo * (1.0 - fy) + hi * fy);
                }
            }
            // E_tot and its gradient per metre.
            let (mut e, mut ex, mut ey) = (0.0, 0.0, 0.0);
            for i in 0..sxt.len() {
                let (dx, dy) = (x - sxt[i], y - syt[i]);
                let d2 = (dx * dx + dy * dy).max(1e-6);
                let ei = if p.alpha == 4.0 { p.sk[i] / (d2 * d2) } else { p.sk[i] * d2.powf(-0.5 * p.alpha) };
                let s = -p.alpha * ei / d2;
                e += ei;
                ex += s * dx;
                ey += s * dy;
            }
            // −∇U + w_c·υ, slopes per km.
            let mut fx_ = -p.w_e * ex * 1000.0 + p.w_c * cur[0];
            let mut fy_ = -p.w_e * ey * 1000.0 + p.w_c * cur[1];
            let (gdx, gdy) = (x - p.goal[j][0], y - p.goal[j][1]);
            let rho_m = (gdx * gdx + gdy * gdy).sqrt();
            if rho_m > 0.0 {
                let rho = rho_m / 1000.0;
                let (a, da) = if rho >= p.floor_km {
                    (0.5 * p.gain * (rho * rho + p.floor_km * p.floor_km), p.gain * rho)
                } else {
                    (p.gain * p.floor_km * rho, p.gain * p.floor_km)
                };
                let spare = (p.t_final - t).max(0.0) * p.speed / 1000.0 - rho;
                let (mf, dm) = if spare >= p.slack_km {
                    (1.0, 0.0)
                } else if spare > 0.05 {
                    (p.slack_km / spare, p.slack_km / (spare * spare))
                } else {
                    (p.slack_km / 0.05, 0.0)
                };
                let pull = mf * da + dm * a;
                fx_ -= gdx / rho_m * pull;
                fy_ -= gdy / rho_m * pull;
            }
            for (o, poly) in p.polygons.iter().enumerate() {
                let b = p.boxes[o];
                let (dx, dy) = ((b[0] - x).max(x - b[2]).max(0.0), (b[1] - y).max(y - b[3]).max(0.0));
                if known[j * p.boxes.len() + o] && (dx * dx + dy * dy).sqrt() <= p.obstacle.1 * 1000.0 {
                    let (c, _) = closest(poly, x, y);
                    let (ax, ay) = (x - c[0], y - c[1]);
                    let d = (ax * ax + ay * ay).sqrt();
                    if d > 0.0 {
                        let du = repulse(d / 1000.0, p.obstacle);
                        fx_ -= ax / d * du;
                        fy_ -= ay / d * du;
                    }
                }
            }
            let mut nearest = (f64::INFINITY, 0.0, 0.0);
            for i in (0..m).filter(|&i| i != j && under_way[i]) {
                let (ax, ay) = (x - qx[i], y - qy[i]);
                let d2 = ax * ax + ay * ay;
                if d2 < nearest.0 {
                    nearest = (d2, ax, ay);
                }
            }
            if nearest.0.is_finite() && nearest.0 > 0.0 {
                let d = nearest.0.sqrt();
                let du = repulse(d / 1000.0, p.vehicle);
                fx_ -= nearest.1 / d * du;
                fy_ -= nearest.2 / d * du;
            }
            for (d, n) in [(x, [1.0, 0.0]), (p.width - x, [-1.0, 0.0]), (y, [0.0, 1.0]), (p.height - y, [0.0, -1.0])] {
                let du = repulse(d / 1000.0, p.wall);
                fx_ -= n[0] * du;
                fy_ -= n[1] * du;
            }
            // Heading, turn-limited arc.
            let command = if fx_ * fx_ + fy_ * fy_ > 0.0 { fy_.atan2(fx_) } else { heading[j] };
            let tau = std::f64::consts::TAU;
            let mut turn = (command - heading[j]).rem_euclid(tau);
            if turn > std::f64::consts::PI {
                turn -= tau;
            }
            let turn = turn.clamp(-p.turn * p.dt, p.turn * p.dt);
            heading[j] += turn;
            let mid = heading[j] - 0.5 * turn;
            let dist = p.speed * p.dt;
            let chord = if turn.abs() > 1e-9 { dist * (0.5 * turn).sin() / (0.5 * turn) } else { dist };
            let (s, c) = mid.sin_cos();
            nxs[j] = x + c * chord;
            nys[j] = y + s * chord;
            // Measurement, detection and the metrics.
            let z: f64 = rng.sample(StandardNormal);
            if e + p.noise_sigma * z >= p.threshold {
                detected[j] = true;
            }
            let ds = chord;
            exposure += e.min(p.cap) * ds;
            let (vx, vy) = ((nxs[j] - x) / p.dt, (nys[j] - y) / p.dt);
            power += ((vx - cur[0]).powi(2) + (vy - cur[1]).powi(2)) * p.dt;
            done += 1;
        }
        for j in 0..m {
            if !under_way[j] {
                continue;
            }
            qx[j] = nxs[j];
            qy[j] = nys[j];
            let (gx, gy) = (qx[j] - p.goal[j][0], qy[j] - p.goal[j][1]);
            under_way[j] = gx * gx + gy * gy > p.tolerance * p.tolerance;
        }
    }
    (done, exposure + power + detected.iter().filter(|d| **d).count() as f64)
}

/// Nanoseconds per vehicle-step of the bare loop on one thread, best of
/// `repeat` rounds over the worlds' missions (vehicle-steps actually done:
/// a vehicle at its goal stops), and the vehicle-steps of one round.
pub fn ns_per_vehicle_step(worlds: &[World], repeat: usize) -> Option<(f64, u64)> {
    let plains: Vec<Plain> = worlds.iter().map(Plain::of).collect::<Option<_>>()?;
    let mut best = f64::INFINITY;
    let mut steps = 0;
    let mut checksum = 0.0;
    for _ in 0..repeat.max(1) {
        let start = Instant::now();
        steps = 0;
        for (r, p) in plains.iter().enumerate() {
            let (n, c) = mission(p, r as u64);
            steps += n;
            checksum += c;
        }
        best = best.min(start.elapsed().as_secs_f64() * 1e9 / steps.max(1) as f64);
    }
    std::hint::black_box(checksum);
    Some((best, steps))
}
