//! The cell-list sums of large networks (`detection.energy_tolerance`)
//! against the exact sum: on random networks of mixed exponents and paths, at
//! random points in and around the network and random times, the indexed
//! E_tot and ∇E_tot differ from the exact ones by no more than the bound the
//! snapshot states, and that bound is within the tolerance.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use silentrun::geometry::Vec2;
use silentrun::sensors::{MIN_INDEXED_SENSORS, PowerLawSensor, Sensor, SensorModel, SensorNetwork, SensorTrajectory};
use std::sync::Arc;

/// `n` sensors over a `side_km` square: α drawn from `alphas`, K ∈ [1, 2000)
/// (K ∈ [0.001, 0.01) for α ≤ 2, whose field reaches across any network), fixed,
/// straight (≤ 2 m/s) and, every 97th, on waypoints (summed exactly through
/// the trait, beside the index).
fn random_network(rng: &mut ChaCha8Rng, n: usize, side_km: f64, alphas: &[f64]) -> SensorNetwork {
    let side = side_km * 1000.0;
    let sensors = (0..n)
        .map(|i| {
            let alpha = alphas[rng.random_range(0..alphas.len())];
            let k = if alpha <= 2.0 { rng.random_range(0.001..0.01) } else { rng.random_range(1.0..2000.0) };
            let law = PowerLawSensor { k, alpha, noise_sigma: 0.0 };
            let p = Vec2::new(rng.random_range(0.0..side), rng.random_range(0.0..side));
            let v = Vec2::new(rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0));
            let trajectory = match i % 97 {
                0 => SensorTrajectory::Waypoints(vec![(0.0, p), (3_600.0, p + v * 3_600.0)]),
                k if k % 2 == 0 => SensorTrajectory::Fixed(p),
                _ => SensorTrajectory::Linear { origin: p, velocity: v, t_ref: 0.0 },
            };
            let model: Arc<dyn SensorModel> = Arc::new(law);
            Sensor { model, trajectory }
        })
        .collect();
    SensorNetwork::new(sensors)
}

#[test]
fn indexed_sums_stay_within_their_stated_bound() {
    let mut rng = ChaCha8Rng::seed_from_u64(15);
    let mut dropped_something = false;
    let mixed = [2.0, 2.7, 3.0, 4.0];
    let steep = [3.0, 4.0, 2.7];
    for (n, side_km, tol, alphas) in [
        (3_000, 400.0, 1e-3, &steep[..]),
        (6_000, 2_000.0, 1e-3, &mixed[..]),
        (4_000, 1_000.0, 1e-1, &mixed[..]),
        (8_000, 3_000.0, 1e-2, &[4.0][..]),
        (2_500, 300.0, 1e-5, &steep[..]),
    ] {
        let net = random_network(&mut rng, n, side_km, alphas).with_energy_tolerance(tol);
        for _ in 0..3 {
            let t = rng.random_range(0.0..3_600.0);
            let snap = net.snapshot(t);
            let bound = snap.error_bound();
            eprintln!("n = {n}, {side_km} km, tol {tol}: bound {bound:?}");
            assert!(
                bound.energy <= tol && bound.gradient_per_km <= tol,
                "n = {n}: bound {bound:?} over tolerance {tol}"
            );
            for _ in 0..300 {
                // Inside the network, around it, and far outside (summed exactly there).
                let side = side_km * 1000.0 * rng.random_range(-0.5f64..1.5).max(-3.0);
                let q = Vec2::new(
                    rng.random_range(-0.2 * side.abs()..1.2 * side.abs()),
                    rng.random_range(-0.3..1.3) * side_km * 1000.0,
                );
                let (e, g) = net.total_energy_and_gradient_at(q, t);
                let (ei, gi) = snap.total_energy_and_gradient(q);
                let e_only = snap.total_energy(q);
                // Summing in another order rounds differently: allow that on top of the bound.
                let rounding = 1e-12 * e.abs() + 1e-300;
                let err_e = (ei - e).abs();
                let err_g = (gi - g).norm() * 1000.0;
                assert!(err_e <= bound.energy + rounding, "n = {n}, q = {q:?}: |ΔE| = {err_e:e} > {:e}", bound.energy);
                assert!((e_only - ei).abs() <= 1e-12 * e.abs() + 1e-300, "energy() and energy_and_gradient() disagree");
                assert!(
                    err_g <= bound.gradient_per_km + 1e-12 * g.norm() * 1000.0 + 1e-300,
                    "n = {n}, q = {q:?}: |Δ∇E| = {err_g:e} per km > {:e}",
                    bound.gradient_per_km
                );
                dropped_something |= err_e > rounding;
            }
        }
    }
    assert!(dropped_something, "the index never left anything out: the test checks nothing");
}

#[test]
fn small_or_exact_networks_are_not_indexed() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let small = random_network(&mut rng, MIN_INDEXED_SENSORS - 1, 100.0, &[4.0]).with_energy_tolerance(1e-2);
    let exact = random_network(&mut rng, 3_000, 100.0, &[2.0, 4.0]);
    for net in [&small, &exact] {
        let snap = net.snapshot(10.0);
        assert_eq!(snap.error_bound().energy, 0.0);
        let q = Vec2::new(50_000.0, 50_000.0);
        // Bit for bit the snapshot's kernel sum (no index in the way).
        assert_eq!(snap.total_energy_and_gradient(q), net.snapshot(10.0).total_energy_and_gradient(q));
    }
}

/// The floor the space–time solvers prune with: on random networks of mixed
/// exponents and paths (fixed, straight, waypoints), E_tot at any time of a
/// window is at least the window's floor, and the floor of a window of one
/// instant is E_tot itself.
#[test]
fn the_energy_floor_of_a_window_is_below_e_tot_throughout_it() {
    let mut rng = ChaCha8Rng::seed_from_u64(16);
    for n in [12, 200] {
        let net = random_network(&mut rng, n, 60.0, &[2.0, 3.0, 4.0, 2.7]);
        for _ in 0..200 {
            let q = Vec2::new(rng.random_range(-5e3..65e3), rng.random_range(-5e3..65e3));
            let ta = rng.random_range(0.0..3_600.0);
            let tb = ta + rng.random_range(0.0..3_600.0);
            let floor = net.energy_floor(q, ta, tb);
            for i in 0..=50 {
                let t = ta + (tb - ta) * i as f64 / 50.0;
                let e = net.total_energy_at(q, t);
                assert!(floor <= e * (1.0 + 1e-12), "n = {n}: floor {floor} above E_tot {e} at t = {t}");
            }
            let e = net.total_energy_at(q, ta);
            assert!((net.energy_floor(q, ta, ta) - e).abs() <= 1e-12 * e, "the floor of an instant is E_tot");
        }
    }
}
