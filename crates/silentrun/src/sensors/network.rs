//! The network as a whole: E_tot (eq. 2), its gradient, and snapshots of the
//! sensors' positions at one time step (computed once, used by every vehicle).
//! Every sum goes through the fused kernel ([`super::kernel`]) for the sensors
//! it fuses, and through the sensors' trait objects for the rest.

use super::index::{ErrorBound, SensorIndex};
use super::kernel::{KernelPositions, SensorKernel};
use super::{Sensor, SensorModel};
use crate::geometry::Vec2;
use crate::units::M_PER_KM;

/// The n sensors of the network.
#[derive(Debug, Clone, Default)]
pub struct SensorNetwork {
    /// The sensors, in scenario order.
    sensors: Vec<Sensor>,
    /// The same sensors as the fused kernel evaluates them (built once here,
    /// so the sensors cannot change under it).
    kernel: SensorKernel,
    /// `detection.energy_tolerance`: the absolute error allowed in a
    /// snapshot's E_tot (and in ∇E_tot, per km); 0 sums every sensor.
    energy_tolerance: f64,
    /// σ of Σ N_i, summed once here: every steering setup reads it, and
    /// summing it per vehicle costs O(n·m).
    total_noise_sigma: f64,
    /// Each sensor's greatest speed, m/s, once here (the rate bound reads it
    /// for every sensor at every point).
    max_speeds: Vec<f64>,
}

/// Fused sensors below this count are always summed whole: a cell list only
/// pays when a query's block holds a small part of the network, and small
/// networks (the paper's, the default's) keep their exact, byte-identical sums.
pub const MIN_INDEXED_SENSORS: usize = 2048;

/// The network frozen at one time: positions s_i(t) beside the models.
#[derive(Debug, Clone)]
pub struct SensorSnapshot<'a> {
    network: &'a SensorNetwork,
    t: f64,
    positions: Vec<Vec2>,
    kernel_positions: KernelPositions,
    /// The fused sensors on a cell list, when the network has a tolerance
    /// and enough sensors (then `kernel_positions` stays empty: the index
    /// holds the same positions, sorted by cell).
    index: Option<SensorIndex>,
    /// Standard deviation of the summed noise Σ N_i (independent AWGN).
    pub total_noise_sigma: f64,
}

impl SensorNetwork {
    /// The network of `sensors` (scenario order kept).
    pub fn new(sensors: Vec<Sensor>) -> SensorNetwork {
        let kernel = SensorKernel::new(&sensors);
        let total_noise_sigma = sensors.iter().map(|s| s.model.noise_sigma().powi(2)).sum::<f64>().sqrt();
        let max_speeds = sensors.iter().map(|s| s.trajectory.max_speed()).collect();
        SensorNetwork { sensors, kernel, energy_tolerance: 0.0, total_noise_sigma, max_speeds }
    }

    /// The network with snapshots whose E_tot may err by up to `tolerance`
    /// (energy units; ∇E_tot by as much per km), summing far sensors only
    /// where their bound allows (see [`SensorSnapshot::error_bound`]). 0, the
    /// default, is exact; a value that is not finite and ≥ 0 is taken as 0
    /// (the scenario's check names `detection.energy_tolerance` first).
    pub fn with_energy_tolerance(mut self, tolerance: f64) -> SensorNetwork {
        self.energy_tolerance = if tolerance.is_finite() && tolerance > 0.0 { tolerance } else { 0.0 };
        self
    }

    /// The tolerance of [`Self::with_energy_tolerance`] (0: exact).
    pub fn energy_tolerance(&self) -> f64 {
        self.energy_tolerance
    }

    /// Whether snapshots put the fused sensors on a cell list.
    fn indexed(&self) -> bool {
        self.energy_tolerance > 0.0 && self.kernel.fused_len() >= MIN_INDEXED_SENSORS
    }

    /// The sensors, in scenario order.
    pub fn sensors(&self) -> &[Sensor] {
        &self.sensors
    }

    /// Number of sensors n.
    pub fn len(&self) -> usize {
        self.sensors.len()
    }

    /// Whether the network has no sensor.
    pub fn is_empty(&self) -> bool {
        self.sensors.is_empty()
    }

    /// Positions of all sensors at `t`.
    pub fn snapshot(&self, t: f64) -> SensorSnapshot<'_> {
        let mut snap = SensorSnapshot {
            network: self,
            t,
            positions: Vec::with_capacity(self.sensors.len()),
            kernel_positions: KernelPositions::default(),
            index: None,
            total_noise_sigma: self.total_noise_sigma(),
        };
        self.snapshot_into(t, &mut snap);
        snap
    }

    /// Refreshes `snap` to time `t`, reusing its storage.
    pub fn snapshot_into<'a>(&'a self, t: f64, snap: &mut SensorSnapshot<'a>) {
        snap.network = self;
        snap.t = t;
        snap.positions.clear();
        snap.positions.extend(self.sensors.iter().map(|s| s.trajectory.position(t)));
        if self.indexed() {
            let index = snap.index.get_or_insert_with(SensorIndex::default);
            index.rebuild(&self.kernel, t, self.energy_tolerance);
            if index.is_built() {
                snap.kernel_positions = KernelPositions::default();
                return;
            }
        }
        snap.index = None;
        self.kernel.positions_into(t, &mut snap.kernel_positions);
    }
}

impl SensorNetwork {
    /// Standard deviation of the summed noise Σ N_i (independent AWGN).
    pub fn total_noise_sigma(&self) -> f64 {
        self.total_noise_sigma
    }

    /// Noise-free E_tot(q, t) and its gradient (per metre) without building a snapshot.
    #[inline]
    pub fn total_energy_and_gradient_at(&self, q: Vec2, t: f64) -> (f64, Vec2) {
        let (mut e, mut g) = self.kernel.energy_and_gradient_at(q, t);
        for &i in self.kernel.general() {
            let s = &self.sensors[i];
            let (ei, gi) = s.model.energy_and_gradient(q - s.trajectory.position(t));
            e += ei;
            g += gi;
        }
        (e, g)
    }

    /// Noise-free E_tot(q, t) without building a snapshot (for solvers that
    /// evaluate the field at arbitrary times).
    #[inline]
    pub fn total_energy_at(&self, q: Vec2, t: f64) -> f64 {
        let mut e = self.kernel.energy_at(q, t);
        for &i in self.kernel.general() {
            let s = &self.sensors[i];
            e += s.model.energy(q - s.trajectory.position(t));
        }
        e
    }

    /// How the noise-free E_tot at `q` can change over the times `[t − r, t + r]`
    /// (see [`EnergyInTime`]): the fused sensors to second order, the others
    /// by their rate bound (a waypoint path's kinks have no second derivative);
    /// everything infinite when the network holds a sensor of another model.
    pub fn energy_in_time(&self, q: Vec2, t: f64, r: f64) -> EnergyInTime {
        let mut sum = self.kernel.energy_in_time(q, t, r);
        for &i in self.kernel.general() {
            let (s, speed) = (&self.sensors[i], self.max_speeds[i]);
            let Some(law) = s.model.power_law() else {
                return EnergyInTime {
                    slope: 0.0,
                    rough_rate: f64::INFINITY,
                    curvature: 0.0,
                    rate: f64::INFINITY,
                    peak: f64::INFINITY,
                };
            };
            let nearest_m = (q - s.trajectory.position(t)).norm() - speed * r;
            let d = (nearest_m / M_PER_KM).max(super::MIN_DISTANCE_KM);
            sum.peak += law.law(d);
            if speed > 0.0 {
                let rate = law.alpha * law.law(d) / d * (speed / M_PER_KM);
                sum.rate += rate;
                sum.rough_rate += rate;
            }
        }
        sum
    }

    /// A bound of |∂E_tot/∂t| (noise-free, per second) at `q` over the times
    /// `[t − r, t + r]`: each power-law sensor's slope `α·K/d^(α+1)` (d in km,
    /// clamped as the law clamps it) at the least distance it can come to `q`
    /// within the window, times its greatest speed. Infinite when the network
    /// holds a sensor of another model (nothing is known of its shape). The
    /// `rate` of [`SensorNetwork::energy_in_time`].
    pub fn energy_rate_bound(&self, q: Vec2, t: f64, r: f64) -> f64 {
        self.energy_in_time(q, t, r).rate
    }

    /// A floor of the noise-free E_tot at `q` over the times `[ta, tb]`: no
    /// more than E_tot(q, t) at any t in the window (for the solvers' pruning).
    /// Each power-law sensor counts at its farthest from `q` over the window
    /// (its law falls with distance); a sensor of another model counts 0, as
    /// nothing is known of its shape.
    pub fn energy_floor(&self, q: Vec2, ta: f64, tb: f64) -> f64 {
        // The fused sensors (fixed or straight) in one pass, the others one by one.
        let general = self.kernel.general().iter().map(|&i| &self.sensors[i]);
        self.kernel.energy_floor(q, ta, tb)
            + general
                .map(|s| match s.model.power_law() {
                    Some(law) => law.energy(Vec2::new(s.trajectory.farthest_squared(q, ta, tb).sqrt(), 0.0)),
                    None => 0.0,
                })
                .sum::<f64>()
    }
}

/// How E_tot at a point can change over a window of times `[t − r, t + r]`
/// ([`SensorNetwork::energy_in_time`]): for every `|τ| ≤ r`,
///
/// ```text
/// |E(t + τ) − E(t) − τ·slope| ≤ |τ|·rough_rate + ½·τ²·curvature,
/// |E(t + τ) − E(t)| ≤ |τ|·rate,       E(t + τ) ≤ peak.
/// ```
///
/// The first line is what lets the refinement of a timed path predict the
/// cost of a tail shifted by a few seconds to second order (a moving sensor's
/// pull changes sign along a path, which a bound of |∂E/∂t| alone ignores).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct EnergyInTime {
    /// ∂E/∂t at `t` of the sensors smooth over the window, per second.
    pub slope: f64,
    /// A bound of |∂E/∂t| over the window of the other sensors (those that may
    /// come within the clamp of the law, waypoint paths), per second.
    pub rough_rate: f64,
    /// A bound of |∂²E/∂t²| over the window of the smooth sensors, per s².
    pub curvature: f64,
    /// A bound of |∂E/∂t| over the window of every sensor, per second
    /// ([`SensorNetwork::energy_rate_bound`]).
    pub rate: f64,
    /// A bound of E over the window.
    pub peak: f64,
}

impl EnergyInTime {
    /// The terms of two sets of sensors together.
    pub fn plus(self, o: EnergyInTime) -> EnergyInTime {
        EnergyInTime {
            slope: self.slope + o.slope,
            rough_rate: self.rough_rate + o.rough_rate,
            curvature: self.curvature + o.curvature,
            rate: self.rate + o.rate,
            peak: self.peak + o.peak,
        }
    }
}

impl SensorSnapshot<'_> {
    /// Sensor positions at the snapshot's time.
    pub fn positions(&self) -> &[Vec2] {
        &self.positions
    }

    /// The snapshot's time, seconds.
    pub fn time(&self) -> f64 {
        self.t
    }

    /// Noise-free E_tot(q) (eq. 2 without N_i).
    #[inline]
    pub fn total_energy(&self, q: Vec2) -> f64 {
        let net = self.network;
        let mut e = match &self.index {
            Some(index) => index.energy(q),
            None => net.kernel.energy(q, &self.kernel_positions),
        };
        for &i in net.kernel.general() {
            e += net.sensors[i].model.energy(q - self.positions[i]);
        }
        e
    }

    /// Noise-free E_tot(q) and its gradient, per metre.
    #[inline]
    pub fn total_energy_and_gradient(&self, q: Vec2) -> (f64, Vec2) {
        let net = self.network;
        let (mut e, mut g) = match &self.index {
            Some(index) => index.energy_and_gradient(q),
            None => net.kernel.energy_and_gradient(q, &self.kernel_positions),
        };
        for &i in net.kernel.general() {
            let (ei, gi) = net.sensors[i].model.energy_and_gradient(q - self.positions[i]);
            e += ei;
            g += gi;
        }
        (e, g)
    }

    /// What this snapshot's sums may leave out of E_tot and ∇E_tot at any
    /// point (stated before any query, from the network's tolerance): zero
    /// when every sensor is summed.
    pub fn error_bound(&self) -> ErrorBound {
        self.index.as_ref().map_or_else(ErrorBound::default, SensorIndex::bound)
    }

    /// Bytes the snapshot holds on the heap (positions, kernel columns, index).
    pub fn heap_bytes(&self) -> usize {
        let f = std::mem::size_of::<f64>();
        self.positions.capacity() * 2 * f
            + self.kernel_positions.heap_bytes()
            + self.index.as_ref().map_or(0, SensorIndex::heap_bytes)
    }

    /// The models, in the order of [`Self::positions`].
    pub fn models(&self) -> impl Iterator<Item = &dyn super::SensorModel> {
        self.network.sensors.iter().map(|s| s.model.as_ref())
    }

    /// The network whose positions these are (their trajectories are known).
    pub fn network(&self) -> &SensorNetwork {
        self.network
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sensors::PowerLawSensor;
    use crate::sensors::trajectory::SensorTrajectory;
    use rand::{Rng, SeedableRng};
    use std::sync::Arc;

    /// On random networks (straight and waypoint paths, α = 2, 4 and 3.3), E_tot changes
    /// by no more than the bound times the time elapsed, anywhere within the bound's window.
    #[test]
    fn the_rate_bound_holds_over_its_window() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let point =
            |rng: &mut rand_chacha::ChaCha8Rng| Vec2::new(rng.random_range(0.0..20e3), rng.random_range(0.0..20e3));
        for case in 0..40 {
            let sensors: Vec<Sensor> = (0..6)
                .map(|i| {
                    let alpha = [2.0, 4.0, 3.3][i % 3];
                    let trajectory = if i % 2 == 0 {
                        let velocity = Vec2::new(rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0));
                        SensorTrajectory::Linear { origin: point(&mut rng), velocity, t_ref: 0.0 }
                    } else {
                        SensorTrajectory::Waypoints(vec![
                            (0.0, point(&mut rng)),
                            (3000.0, point(&mut rng)),
                            (9000.0, point(&mut rng)),
                        ])
                    };
                    Sensor { model: Arc::new(PowerLawSensor { k: 50.0, alpha, noise_sigma: 0.0 }), trajectory }
                })
                .collect();
            let net = SensorNetwork::new(sensors);
            for _ in 0..50 {
                let (q, t, r) = (point(&mut rng), rng.random_range(0.0..10e3), rng.random_range(1.0..600.0));
                let bound = net.energy_rate_bound(q, t, r);
                let e = net.total_energy_at(q, t);
                for k in 1..=20 {
                    let dt = r * f64::from(k) / 20.0 * if k % 2 == 0 { 1.0 } else { -1.0 };
                    let change = (net.total_energy_at(q, t + dt) - e).abs();
                    assert!(
                        change <= bound * dt.abs() * (1.0 + 1e-9) + 1e-12 * e,
                        "case {case}: {change} > {bound}·{dt}"
                    );
                }
            }
        }
    }

    /// A random network of every kind the floor and the rate bound sum: fixed,
    /// straight (fused) and waypoint (not) paths, α = 2, 4 and 3.3.
    fn mixed(rng: &mut rand_chacha::ChaCha8Rng) -> Vec<Sensor> {
        let point =
            |rng: &mut rand_chacha::ChaCha8Rng| Vec2::new(rng.random_range(0.0..20e3), rng.random_range(0.0..20e3));
        (0..9)
            .map(|i| {
                let trajectory = match i % 3 {
                    0 => SensorTrajectory::Fixed(point(rng)),
                    1 => {
                        let velocity = Vec2::new(rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0));
                        SensorTrajectory::Linear { origin: point(rng), velocity, t_ref: 500.0 }
                    }
                    _ => {
                        SensorTrajectory::Waypoints(vec![(0.0, point(rng)), (4000.0, point(rng)), (9000.0, point(rng))])
                    }
                };
                let alpha = [2.0, 4.0, 3.3][(i / 3) % 3];
                Sensor { model: Arc::new(PowerLawSensor { k: 50.0, alpha, noise_sigma: 0.0 }), trajectory }
            })
            .collect()
    }

    /// The floor over a window is no more than E_tot at any time of it, and
    /// the fused sum is the per-sensor definition (each sensor at its farthest
    /// over the window) to rounding; the rate bound likewise.
    #[test]
    fn the_floor_holds_over_its_window_and_the_fused_sums_are_the_definitions() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(12);
        for case in 0..40 {
            let sensors = mixed(&mut rng);
            let net = SensorNetwork::new(sensors.clone());
            for _ in 0..50 {
                let q = Vec2::new(rng.random_range(0.0..20e3), rng.random_range(0.0..20e3));
                let ta = rng.random_range(0.0..8e3);
                let tb = ta + rng.random_range(0.0..3e3);
                let floor = net.energy_floor(q, ta, tb);
                let definition: f64 = sensors
                    .iter()
                    .map(|s| {
                        let law = s.model.power_law().unwrap();
                        law.energy(Vec2::new(s.trajectory.farthest_squared(q, ta, tb).sqrt(), 0.0))
                    })
                    .sum();
                assert!((floor - definition).abs() <= 1e-12 * definition, "case {case}: {floor} vs {definition}");
                for k in 0..=10 {
                    let t = ta + (tb - ta) * f64::from(k) / 10.0;
                    assert!(
                        floor <= net.total_energy_at(q, t) * (1.0 + 1e-12),
                        "case {case}: floor above E_tot at {t}"
                    );
                }
                let (t, r) = (rng.random_range(0.0..10e3), rng.random_range(1.0..600.0));
                let bound = net.energy_rate_bound(q, t, r);
                let definition: f64 = sensors
                    .iter()
                    .map(|s| {
                        let law = s.model.power_law().unwrap();
                        let speed = s.trajectory.max_speed();
                        let nearest = (q - s.trajectory.position(t)).norm() - speed * r;
                        let d = (nearest / M_PER_KM).max(crate::sensors::MIN_DISTANCE_KM);
                        law.alpha * law.law(d) / d * (speed / M_PER_KM)
                    })
                    .sum();
                assert!((bound - definition).abs() <= 1e-12 * definition, "case {case}: {bound} vs {definition}");
            }
        }
    }

    /// The expansion in time holds over its window, for every kind of sensor
    /// (fixed, straight and waypoint paths, α = 2, 4 and 3.3, sensors passing
    /// within the law's clamp): E(t + τ) against E(t) + τ·slope, the rate and
    /// the peak; and its slope
    /// is ∂E/∂t (central differences) where every sensor is smooth, so that the
    /// terms are not merely loose.
    #[test]
    fn the_expansion_in_time_holds_over_its_window() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(21);
        let (mut checked, mut smooth) = (0, 0);
        for case in 0..40 {
            let mut sensors = mixed(&mut rng);
            if case % 2 == 0 {
                // Without the waypoint paths (rough by construction), to check the slope too.
                sensors.retain(|s| !matches!(s.trajectory, SensorTrajectory::Waypoints(_)));
            }
            // One straight sensor that passes within 5 m of (10 km, 10 km) at t = 3000 s.
            let velocity = Vec2::new(rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0));
            let origin = Vec2::new(10e3, 10e3) + Vec2::new(velocity.y, -velocity.x).normalize() * 5.0;
            sensors.push(Sensor {
                model: Arc::new(PowerLawSensor { k: 50.0, alpha: 2.0, noise_sigma: 0.0 }),
                trajectory: SensorTrajectory::Linear { origin, velocity, t_ref: 3000.0 },
            });
            let net = SensorNetwork::new(sensors);
            for probe in 0..50 {
                let near = probe % 5 == 0;
                let q = if near {
                    Vec2::new(10e3 + rng.random_range(-30.0..30.0), 10e3 + rng.random_range(-30.0..30.0))
                } else {
                    Vec2::new(rng.random_range(0.0..20e3), rng.random_range(0.0..20e3))
                };
                let t = if near { 3000.0 + rng.random_range(-60.0..60.0) } else { rng.random_range(0.0..10e3) };
                let r = rng.random_range(1.0..600.0);
                let x = net.energy_in_time(q, t, r);
                let e = net.total_energy_at(q, t);
                for k in 1..=20 {
                    let tau = r * f64::from(k) / 20.0 * if k % 2 == 0 { 1.0 } else { -1.0 };
                    let et = net.total_energy_at(q, t + tau);
                    let slack = 1e-9 * (e + et);
                    let off = (et - e - tau * x.slope).abs();
                    let allowed = tau.abs() * x.rough_rate + 0.5 * tau * tau * x.curvature;
                    assert!(off <= allowed * (1.0 + 1e-9) + slack, "case {case}, τ {tau}: {off} > {allowed}");
                    assert!((et - e).abs() <= tau.abs() * x.rate * (1.0 + 1e-9) + slack, "case {case}: rate");
                    assert!(et <= x.peak * (1.0 + 1e-12), "case {case}: {et} above the peak {}", x.peak);
                    checked += 1;
                }
                if x.rough_rate == 0.0 {
                    smooth += 1;
                    let eps = 1e-3;
                    let central = (net.total_energy_at(q, t + eps) - net.total_energy_at(q, t - eps)) / (2.0 * eps);
                    let scale = x.rate.max(1e-300);
                    assert!((central - x.slope).abs() <= 1e-5 * scale, "case {case}: slope {} vs {central}", x.slope);
                }
            }
        }
        // Half the networks have no waypoint path: most of their probes are smooth.
        assert!(checked == 40 * 50 * 20 && smooth >= 500, "{checked} checks, {smooth} smooth");
    }

    /// A network of straight and fixed sensors, away from the clamp, is smooth:
    /// no rough part, and a slope of the right sign for a sensor coming nearer.
    #[test]
    fn straight_sensors_are_smooth_in_time() {
        let toward = Sensor {
            model: Arc::new(PowerLawSensor { k: 50.0, alpha: 4.0, noise_sigma: 0.0 }),
            trajectory: SensorTrajectory::Linear {
                origin: Vec2::new(-3000.0, 0.0),
                velocity: Vec2::new(1.0, 0.0),
                t_ref: 0.0,
            },
        };
        let fixed = Sensor {
            model: Arc::new(PowerLawSensor { k: 50.0, alpha: 2.0, noise_sigma: 0.0 }),
            trajectory: SensorTrajectory::Fixed(Vec2::new(0.0, 2000.0)),
        };
        let net = SensorNetwork::new(vec![toward, fixed]);
        let x = net.energy_in_time(Vec2::zeros(), 0.0, 100.0);
        assert_eq!(x.rough_rate, 0.0);
        assert!(x.slope > 0.0 && x.slope <= x.rate && x.curvature > 0.0, "{x:?}");
    }

    #[test]
    fn the_rate_bound_is_zero_for_still_sensors_and_infinite_for_unknown_models() {
        let still = Sensor {
            model: Arc::new(PowerLawSensor { k: 50.0, alpha: 4.0, noise_sigma: 0.0 }),
            trajectory: SensorTrajectory::Fixed(Vec2::new(1.0, 2.0)),
        };
        assert_eq!(SensorNetwork::new(vec![still]).energy_rate_bound(Vec2::new(500.0, 0.0), 0.0, 100.0), 0.0);
        #[derive(Debug)]
        struct Flat;
        impl SensorModel for Flat {
            fn energy(&self, _: Vec2) -> f64 {
                1.0
            }
            fn energy_and_gradient(&self, _: Vec2) -> (f64, Vec2) {
                (1.0, Vec2::zeros())
            }
            fn noise_sigma(&self) -> f64 {
                0.0
            }
        }
        let other = Sensor { model: Arc::new(Flat), trajectory: SensorTrajectory::Fixed(Vec2::zeros()) };
        assert!(SensorNetwork::new(vec![other]).energy_rate_bound(Vec2::zeros(), 0.0, 1.0).is_infinite());
    }
}
