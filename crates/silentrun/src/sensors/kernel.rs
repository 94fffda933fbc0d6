//! The fused sensor kernel: E_tot (eq. 2) and its gradient in one pass over
//! sensors stored as plain arrays.
//!
//! Every planner step of every vehicle, every sample of the optimal solvers
//! and every pixel of the figures sums eq. 1 over the network, so this sum is
//! the program's inner loop. The [`SensorModel`] trait keeps sensors open to
//! other models; the sensors that are the paper's law (K / d^α, [`PowerLawSensor`](super::PowerLawSensor))
//! on fixed or straight trajectories — every sensor of the scenarios silentrun
//! draws — are copied here, grouped by α, as columns (struct of arrays):
//!
//! - no dynamic call and no trajectory `match` per sensor: a straight
//!   trajectory is `x0 + v·t`, evaluated inline;
//! - distances stay squared: E = K_m / (d²)^(α/2) with K_m = K·1000^α (the
//!   paper's K is per km^α), so even α needs neither a square root nor `powf`;
//!   the gradient is −α·E·r / d²;
//! - two independent partial sums, so the loop's body fills an SSE2 register
//!   and its additions do not wait on each other.
//!
//! The other sensors (other models, waypoint trajectories) are summed through
//! their trait objects after the fused groups. The kernel is built once with
//! the network and is immutable, so threads share it.

use super::{MIN_DISTANCE_KM, Sensor, SensorTrajectory};
use crate::geometry::Vec2;
use crate::units::M_PER_KM;

/// Squared distances below this (m²) are clamped, as [`MIN_DISTANCE_KM`]: E is singular at a sensor.
const MIN_D2_M2: f64 = (MIN_DISTANCE_KM * M_PER_KM) * (MIN_DISTANCE_KM * M_PER_KM);

/// How E falls with the squared distance d² (m²), per group of equal α.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Law {
    /// α = 2: K_m / d².
    InverseSquare,
    /// α = 4: K_m / (d²)² (the default scenario's).
    InverseFourth,
    /// Any other α: K_m · (d²)^(−α/2).
    Power(f64),
}

impl Law {
    fn of(alpha: f64) -> Law {
        match alpha {
            2.0 => Law::InverseSquare,
            4.0 => Law::InverseFourth,
            a => Law::Power(a),
        }
    }
}

/// One law as code: E / K_m and α·E / (K_m·d²) at squared distance `d2`
/// (already clamped). Each law is its own type so that every loop over a
/// group is compiled for its law, with no branch inside.
pub(super) trait Shape: Copy {
    fn shape(self, d2: f64) -> (f64, f64);
}

#[derive(Clone, Copy)]
pub(super) struct InverseSquare;
#[derive(Clone, Copy)]
pub(super) struct InverseFourth;
#[derive(Clone, Copy)]
pub(super) struct Power(pub(super) f64);

impl Shape for InverseSquare {
    #[inline(always)]
    fn shape(self, d2: f64) -> (f64, f64) {
        let inv = 1.0 / d2;
        (inv, 2.0 * inv * inv)
    }
}

impl Shape for InverseFourth {
    #[inline(always)]
    fn shape(self, d2: f64) -> (f64, f64) {
        let inv = 1.0 / d2;
        let e = inv * inv;
        (e, 4.0 * e * inv)
    }
}

impl Shape for Power {
    #[inline(always)]
    fn shape(self, d2: f64) -> (f64, f64) {
        let e = d2.powf(-0.5 * self.0);
        (e, self.0 * e / d2)
    }
}

/// Calls `$body` with the group's law as a [`Shape`] value bound to `$shape`.
macro_rules! with_shape {
    ($law:expr, $shape:ident => $body:expr) => {
        match $law {
            Law::InverseSquare => {
                let $shape = InverseSquare;
                $body
            }
            Law::InverseFourth => {
                let $shape = InverseFourth;
                $body
            }
            Law::Power(a) => {
                let $shape = Power(a);
                $body
            }
        }
    };
}
pub(super) use with_shape;

/// Sensors of one law, as columns. Positions at time t are `x0 + vx·t`.
#[derive(Debug, Clone)]
pub(super) struct LawGroup {
    pub(super) law: Law,
    /// The group's exponent α.
    pub(super) alpha: f64,
    /// Position at t = 0, m.
    pub(super) x0: Vec<f64>,
    pub(super) y0: Vec<f64>,
    /// Velocity, m/s (zero for a fixed sensor).
    pub(super) vx: Vec<f64>,
    pub(super) vy: Vec<f64>,
    /// K·1000^α: the gain for distances in metres.
    pub(super) k_m: Vec<f64>,
}

/// The network as the kernel evaluates it: fused groups and the rest.
#[derive(Debug, Clone, Default)]
pub(crate) struct SensorKernel {
    groups: Vec<LawGroup>,
    /// Indices (in scenario order) of the sensors summed through their trait objects.
    general: Vec<usize>,
    /// How many sensors are fused (every sensor not in `general`).
    fused_len: usize,
}

/// Sensor positions at one time in the kernel's order, for evaluating many
/// points at that time (a planner step's vehicles, a figure's pixels).
#[derive(Debug, Clone, Default)]
pub(crate) struct KernelPositions {
    x: Vec<f64>,
    y: Vec<f64>,
}

impl KernelPositions {
    /// Bytes held on the heap.
    pub(crate) fn heap_bytes(&self) -> usize {
        (self.x.capacity() + self.y.capacity()) * std::mem::size_of::<f64>()
    }
}

impl SensorKernel {
    /// Splits `sensors` into fused groups (the paper's law on fixed or
    /// straight trajectories) and the rest.
    pub(crate) fn new(sensors: &[Sensor]) -> SensorKernel {
        let mut kernel = SensorKernel::default();
        // The sensor's law and its position at t = 0 and velocity, if it is fused.
        let fusable = |s: &Sensor| {
            let linear = match &s.trajectory {
                SensorTrajectory::Fixed(p) => Some((*p, Vec2::zeros())),
                SensorTrajectory::Linear { origin, velocity, t_ref } => Some((origin - velocity * *t_ref, *velocity)),
                SensorTrajectory::Waypoints(_) => None,
            };
            match (s.model.power_law(), linear) {
                (Some(law), Some((p0, v))) if law.k.is_finite() && law.alpha.is_finite() => Some((law, p0, v)),
                _ => None,
            }
        };
        // Two passes, so that each group's columns are allocated once at their
        // size (a million sensors: no temporary copy, no doubling slack).
        let mut counts: Vec<(f64, usize)> = Vec::new();
        for (i, s) in sensors.iter().enumerate() {
            match fusable(s) {
                Some((law, _, _)) => match counts.iter_mut().find(|(a, _)| *a == law.alpha) {
                    Some((_, c)) => *c += 1,
                    None => counts.push((law.alpha, 1)),
                },
                None => kernel.general.push(i),
            }
        }
        kernel.groups = counts
            .iter()
            .map(|&(alpha, n)| LawGroup {
                law: Law::of(alpha),
                alpha,
                x0: Vec::with_capacity(n),
                y0: Vec::with_capacity(n),
                vx: Vec::with_capacity(n),
                vy: Vec::with_capacity(n),
                k_m: Vec::with_capacity(n),
            })
            .collect();
        let k_scales: Vec<f64> = counts.iter().map(|&(alpha, _)| M_PER_KM.powf(alpha)).collect();
        for (law, p0, v) in sensors.iter().filter_map(fusable) {
            let g = counts.iter().position(|(a, _)| *a == law.alpha).expect("counted in the first pass");
            let group = &mut kernel.groups[g];
            group.x0.push(p0.x);
            group.y0.push(p0.y);
            group.vx.push(v.x);
            group.vy.push(v.y);
            group.k_m.push(law.k * k_scales[g]);
        }
        kernel.fused_len = sensors.len() - kernel.general.len();
        kernel
    }

    /// The fused groups, one per exponent α.
    pub(super) fn groups(&self) -> &[LawGroup] {
        &self.groups
    }

    /// Number of fused sensors.
    pub(super) fn fused_len(&self) -> usize {
        self.fused_len
    }

    /// Indices of the sensors the kernel does not fuse.
    pub(crate) fn general(&self) -> &[usize] {
        &self.general
    }

    /// Positions of the fused sensors at `t`, into `out` (its storage reused).
    pub(crate) fn positions_into(&self, t: f64, out: &mut KernelPositions) {
        out.x.clear();
        out.y.clear();
        for g in &self.groups {
            out.x.extend(g.x0.iter().zip(&g.vx).map(|(x, v)| x + v * t));
            out.y.extend(g.y0.iter().zip(&g.vy).map(|(y, v)| y + v * t));
        }
    }

    /// Σ E_i of the fused sensors at `q` (m) with their positions `at`.
    #[inline]
    pub(crate) fn energy(&self, q: Vec2, at: &KernelPositions) -> f64 {
        let mut start = 0;
        let mut e = 0.0;
        for g in &self.groups {
            let n = g.k_m.len();
            let (x, y) = (&at.x[start..start + n], &at.y[start..start + n]);
            e += with_shape!(g.law, law => energy_sum(law, q, x, y, &g.k_m));
            start += n;
        }
        e
    }

    /// Σ E_i and Σ ∇E_i (per metre) of the fused sensors at `q` with their positions `at`.
    #[inline]
    pub(crate) fn energy_and_gradient(&self, q: Vec2, at: &KernelPositions) -> (f64, Vec2) {
        let mut start = 0;
        let (mut e, mut gx, mut gy) = (0.0, 0.0, 0.0);
        for g in &self.groups {
            let n = g.k_m.len();
            let (x, y) = (&at.x[start..start + n], &at.y[start..start + n]);
            let (ge, ggx, ggy) = with_shape!(g.law, law => energy_gradient_sum(law, q, x, y, &g.k_m));
            e += ge;
            gx += ggx;
            gy += ggy;
            start += n;
        }
        (e, Vec2::new(gx, gy))
    }

    /// Σ E_i of the fused sensors at `q` (m) and time `t` (s), positions inline.
    #[inline]
    pub(crate) fn energy_at(&self, q: Vec2, t: f64) -> f64 {
        let mut e = 0.0;
        for g in &self.groups {
            e += with_shape!(g.law, law => energy_sum_at(law, q, t, g));
        }
        e
    }

    /// Σ E_i and Σ ∇E_i (per metre) of the fused sensors at `q` and time `t`.
    #[inline]
    pub(crate) fn energy_and_gradient_at(&self, q: Vec2, t: f64) -> (f64, Vec2) {
        let (mut e, mut gx, mut gy) = (0.0, 0.0, 0.0);
        for g in &self.groups {
            let (ge, ggx, ggy) = with_shape!(g.law, law => energy_gradient_sum_at(law, q, t, g));
            e += ge;
            gx += ggx;
            gy += ggy;
        }
        (e, Vec2::new(gx, gy))
    }

    /// Σ over the fused sensors of E at each one's farthest from `q` (m) over
    /// the times `[ta, tb]` (s): no more than Σ E at any time of the window,
    /// since E falls with distance and the distance to a point moving on a
    /// straight line is farthest at an end of the window. For the solvers'
    /// pruning ([`super::SensorNetwork::energy_floor`]).
    pub(crate) fn energy_floor(&self, q: Vec2, ta: f64, tb: f64) -> f64 {
        let mut e = 0.0;
        for g in &self.groups {
            e += with_shape!(g.law, law => floor_sum(law, q, ta, tb, g));
        }
        e
    }

    /// How Σ E_i of the fused sensors at `q` (m) can change over the times
    /// `[t − r, t + r]` (s): [`super::EnergyInTime`]'s terms, summed sensor by
    /// sensor (see [`super::SensorNetwork::energy_in_time`]).
    pub(crate) fn energy_in_time(&self, q: Vec2, t: f64, r: f64) -> super::EnergyInTime {
        let mut sum = super::EnergyInTime::default();
        for g in &self.groups {
            let part = with_shape!(g.law, law => in_time_sum(law, q, t, r, g));
            sum = sum.plus(part);
        }
        sum
    }
}

/// [`SensorKernel::energy_floor`] over one group.
#[inline(always)]
fn floor_sum(law: impl Shape, q: Vec2, ta: f64, tb: f64, g: &LawGroup) -> f64 {
    let n = g.k_m.len();
    let (x0, y0, vx, vy, k) = (&g.x0[..n], &g.y0[..n], &g.vx[..n], &g.vy[..n], &g.k_m[..n]);
    sum_lanes(n, |i| {
        let d2 = |t: f64| {
            let (dx, dy) = (q.x - (x0[i] + vx[i] * t), q.y - (y0[i] + vy[i] * t));
            dx * dx + dy * dy
        };
        k[i] * law.shape(d2(ta).max(d2(tb)).max(MIN_D2_M2)).0
    })
}

/// [`SensorKernel::energy_in_time`] over one group. Per sensor at distance d
/// from `q`, moving at speed u, no nearer than d⁻ = d − u·r over the window:
/// E ≤ K_m·E(d⁻), |∂E/∂t| ≤ K_m·α·d⁻^(−α−1)·u (the speed from the velocity: a
/// million sensors keep their bytes), and
/// where d⁻ stays above the clamp, ∂E/∂t = K_m·α·d^(−α−2)·(r·v) at `t` (r = q −
/// position, v the velocity) and |∂²E/∂t²| ≤ K_m·α(α+1)·d⁻^(−α−2)·u² over the
/// window (the second derivative is K_m·α·d^(−α−2)·((α+2)(r·v)²/d² − u²), and
/// (r·v)² ≤ d²u²). A sensor that may come within the clamp counts with its
/// rate bound alone.
fn in_time_sum(law: impl Shape, q: Vec2, t: f64, r: f64, g: &LawGroup) -> super::EnergyInTime {
    let min_d = MIN_DISTANCE_KM * M_PER_KM;
    let n = g.k_m.len();
    let (x0, y0, vx, vy, k) = (&g.x0[..n], &g.y0[..n], &g.vx[..n], &g.vy[..n], &g.k_m[..n]);
    let curving = g.alpha + 1.0;
    let term = |i: usize| {
        let (vx, vy, k) = (vx[i], vy[i], k[i]);
        let (dx, dy) = (q.x - (x0[i] + vx * t), q.y - (y0[i] + vy * t));
        let d2 = dx * dx + dy * dy;
        let speed = (vx * vx + vy * vy).sqrt();
        let least = d2.sqrt() - speed * r;
        let nearest = least.max(min_d);
        let (shape, slope) = law.shape(nearest * nearest);
        let rate = k * slope * nearest * speed;
        // A sensor that may come within the clamp is rough, the others smooth.
        let smooth = least > min_d;
        let now = law.shape(d2.max(MIN_D2_M2)).1;
        super::EnergyInTime {
            slope: if smooth { k * now * (dx * vx + dy * vy) } else { 0.0 },
            rough_rate: if smooth { 0.0 } else { rate },
            curvature: if smooth { k * curving * slope * speed * speed } else { 0.0 },
            rate,
            peak: k * shape,
        }
    };
    (0..n).map(term).fold(super::EnergyInTime::default(), super::EnergyInTime::plus)
}

/// Σ K_m·E over sensors at (`x`, `y`).
#[inline(always)]
pub(super) fn energy_sum(law: impl Shape, q: Vec2, x: &[f64], y: &[f64], k: &[f64]) -> f64 {
    let (x, y) = (&x[..k.len()], &y[..k.len()]);
    sum_lanes(k.len(), |i| {
        let (dx, dy) = (q.x - x[i], q.y - y[i]);
        k[i] * law.shape((dx * dx + dy * dy).max(MIN_D2_M2)).0
    })
}

/// Σ K_m·E and its gradient over sensors at (`x`, `y`).
#[inline(always)]
pub(super) fn energy_gradient_sum(law: impl Shape, q: Vec2, x: &[f64], y: &[f64], k: &[f64]) -> (f64, f64, f64) {
    let (x, y) = (&x[..k.len()], &y[..k.len()]);
    sum_lanes3(k.len(), |i| {
        let (dx, dy) = (q.x - x[i], q.y - y[i]);
        let (shape, slope) = law.shape((dx * dx + dy * dy).max(MIN_D2_M2));
        (k[i] * shape, -k[i] * slope * dx, -k[i] * slope * dy)
    })
}

/// [`energy_sum`] with the group's positions at `t` computed inline.
#[inline(always)]
fn energy_sum_at(law: impl Shape, q: Vec2, t: f64, g: &LawGroup) -> f64 {
    let n = g.k_m.len();
    let (x0, y0, vx, vy) = (&g.x0[..n], &g.y0[..n], &g.vx[..n], &g.vy[..n]);
    sum_lanes(n, |i| {
        let dx = q.x - (x0[i] + vx[i] * t);
        let dy = q.y - (y0[i] + vy[i] * t);
        g.k_m[i] * law.shape((dx * dx + dy * dy).max(MIN_D2_M2)).0
    })
}

/// [`energy_gradient_sum`] with the group's positions at `t` computed inline.
#[inline(always)]
fn energy_gradient_sum_at(law: impl Shape, q: Vec2, t: f64, g: &LawGroup) -> (f64, f64, f64) {
    let n = g.k_m.len();
    let (x0, y0, vx, vy) = (&g.x0[..n], &g.y0[..n], &g.vx[..n], &g.vy[..n]);
    sum_lanes3(n, |i| {
        let dx = q.x - (x0[i] + vx[i] * t);
        let dy = q.y - (y0[i] + vy[i] * t);
        let (shape, slope) = law.shape((dx * dx + dy * dy).max(MIN_D2_M2));
        (g.k_m[i] * shape, -g.k_m[i] * slope * dx, -g.k_m[i] * slope * dy)
    })
}

/// Σ_{i<n} f(i) in two interleaved partial sums (lane i mod 2, the width
/// of an SSE2 register of f64), then the lanes in a fixed order: the same
/// result whatever the machine, and a body the compiler runs two at a time.
#[inline(always)]
fn sum_lanes(n: usize, f: impl Fn(usize) -> f64) -> f64 {
    let (mut a, mut b) = (0.0, 0.0);
    let mut i = 0;
    while i + 1 < n {
        a += f(i);
        b += f(i + 1);
        i += 2;
    }
    if i < n {
        a += f(i);
    }
    a + b
}

/// [`sum_lanes`] for three sums at once (E and the gradient's components).
#[inline(always)]
fn sum_lanes3(n: usize, f: impl Fn(usize) -> (f64, f64, f64)) -> (f64, f64, f64) {
    let (mut a, mut b) = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0));
    let mut i = 0;
    while i + 1 < n {
        let (x, y, z) = f(i);
        a = (a.0 + x, a.1 + y, a.2 + z);
        let (x, y, z) = f(i + 1);
        b = (b.0 + x, b.1 + y, b.2 + z);
        i += 2;
    }
    if i < n {
        let (x, y, z) = f(i);
        a = (a.0 + x, a.1 + y, a.2 + z);
    }
    (a.0 + b.0, a.1 + b.1, a.2 + b.2)
}

#[cfg(test)]
mod tests {
    use super::super::{PowerLawSensor, SensorModel, SensorNetwork};
    use super::*;
    use rand::{Rng, SeedableRng};
    use std::sync::Arc;

    /// A model the kernel cannot fuse: the law with a constant added.
    #[derive(Debug)]
    struct Offset(PowerLawSensor);
    impl SensorModel for Offset {
        fn energy(&self, r: Vec2) -> f64 {
            self.0.energy(r) + 0.25
        }
        fn energy_and_gradient(&self, r: Vec2) -> (f64, Vec2) {
            let (e, g) = self.0.energy_and_gradient(r);
            (e + 0.25, g)
        }
        fn noise_sigma(&self) -> f64 {
            0.0
        }
    }

    /// Every kind of sensor the kernel sees: fused laws α = 2, 4 and 2.7 on
    /// fixed and straight trajectories, and unfused ones (waypoints, another model).
    fn mixed_network(rng: &mut rand_chacha::ChaCha8Rng, n: usize) -> SensorNetwork {
        let sensors = (0..n)
            .map(|i| {
                let law = PowerLawSensor {
                    k: rng.random_range(1.0..2000.0),
                    alpha: [2.0, 4.0, 2.7][i % 3],
                    noise_sigma: 0.0,
                };
                let p = Vec2::new(rng.random_range(0.0..50_000.0), rng.random_range(0.0..50_000.0));
                let v = Vec2::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
                let trajectory = match i % 4 {
                    0 => SensorTrajectory::Fixed(p),
                    1 | 2 => SensorTrajectory::Linear { origin: p, velocity: v, t_ref: 600.0 },
                    _ => SensorTrajectory::Waypoints(vec![(0.0, p), (20_000.0, p + v * 20_000.0)]),
                };
                let model: Arc<dyn SensorModel> = if i % 7 == 5 { Arc::new(Offset(law)) } else { Arc::new(law) };
                Sensor { model, trajectory }
            })
            .collect();
        SensorNetwork::new(sensors)
    }

    /// The sum through the trait objects, one sensor at a time (the definition).
    fn by_trait(net: &SensorNetwork, q: Vec2, t: f64) -> (f64, Vec2) {
        net.sensors().iter().fold((0.0, Vec2::zeros()), |(e, g), s| {
            let (ei, gi) = s.model.energy_and_gradient(q - s.trajectory.position(t));
            (e + ei, g + gi)
        })
    }

    #[test]
    fn fused_sums_equal_the_per_sensor_definition() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for n in [0, 1, 3, 4, 5, 12, 31] {
            let net = mixed_network(&mut rng, n);
            for _ in 0..200 {
                let q = Vec2::new(rng.random_range(-5_000.0..55_000.0), rng.random_range(-5_000.0..55_000.0));
                let t = rng.random_range(0.0..21_600.0);
                let (e, g) = by_trait(&net, q, t);
                let snap = net.snapshot(t);
                let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs().max(1e-300);
                for (ek, gk) in [
                    net.total_energy_and_gradient_at(q, t),
                    snap.total_energy_and_gradient(q),
                    (net.total_energy_at(q, t), g),
                    (snap.total_energy(q), g),
                ] {
                    assert!(close(ek, e), "n = {n}: E {ek} vs {e}");
                    let scale = g.norm().max(1e-300);
                    assert!((gk - g).norm() <= 1e-12 * scale, "n = {n}: ∇E {gk:?} vs {g:?}");
                }
            }
        }
    }

    #[test]
    fn only_the_paper_law_on_straight_paths_is_fused() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let net = mixed_network(&mut rng, 28);
        let kernel = SensorKernel::new(net.sensors());
        for (i, s) in net.sensors().iter().enumerate() {
            let fusable = s.model.power_law().is_some() && !matches!(s.trajectory, SensorTrajectory::Waypoints(_));
            assert_eq!(kernel.general().contains(&i), !fusable, "sensor {i}");
        }
        assert_eq!(kernel.fused_len, net.len() - kernel.general().len());
        assert_eq!(kernel.groups.iter().map(|g| g.k_m.len()).sum::<usize>(), kernel.fused_len);
        assert_eq!(kernel.groups.len(), 3, "one group per exponent");
    }

    #[test]
    fn a_target_on_a_sensor_is_finite() {
        let s = Sensor {
            model: Arc::new(PowerLawSensor { k: 10.0, alpha: 4.0, noise_sigma: 0.0 }),
            trajectory: SensorTrajectory::Fixed(Vec2::new(5.0, 5.0)),
        };
        let net = SensorNetwork::new(vec![s]);
        let (e, g) = net.total_energy_and_gradient_at(Vec2::new(5.0, 5.0), 0.0);
        assert!(e.is_finite() && e > 0.0 && g.norm() == 0.0);
    }
}
