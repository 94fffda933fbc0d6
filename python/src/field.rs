//! Fields over S on a grid: the noise-free total sensor energy, the
//! potential a potential-field vehicle follows, and the current.

use crate::{buffer, check_strategy, err, scenario_of};
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use silentrun::currents::build::build_current;
use silentrun::geometry::Vec2;
use silentrun::planner::potential_field::NAME as POTENTIAL_FIELD;
use silentrun::potential::{Situation, TermKind};
use silentrun::registry::Registry;
use silentrun::scenario::resolve_named;
use silentrun::sim::World;

/// At most this many values per field (times × nodes): 8 × 10⁷ f64 = 640 MB per field.
const MAX_VALUES: usize = 80_000_000;

/// The grid's node coordinates along one side of S: 0, h, 2h, … up to the side's length.
fn axis(length: f64, h: f64) -> Vec<f64> {
    let n = (length / h + 1e-9).floor() as usize;
    (0..=n).map(|i| i as f64 * h).collect()
}

/// The fields of one draw of a scenario (run `run_index`) on the nodes (i·h, j·h) of S at
/// `times` (s): E_tot (noise-free, uncapped), U of vehicle `vehicle` under the potential-field
/// strategy (every obstacle known, no other vehicle, boundary repulsion left out, as the
/// potential figures draw it; None: not computed) and the current (u, v) in m/s. Each field is
/// a flat buffer in (time, y, x) order. Returns (x_m, y_m, e_tot, potential, u, v, notes).
#[pyfunction]
#[pyo3(signature = (kind, value, times, resolution_m=1000.0, seed=None, run_index=0, vehicle=Some(0)))]
#[allow(clippy::type_complexity, clippy::too_many_arguments)]
fn field<'py>(
    py: Python<'py>,
    kind: &str,
    value: &str,
    times: Vec<f64>,
    resolution_m: f64,
    seed: Option<u64>,
    run_index: u64,
    vehicle: Option<usize>,
) -> PyResult<(
    Vec<f64>,
    Vec<f64>,
    Bound<'py, PyBytes>,
    Option<Bound<'py, PyBytes>>,
    Bound<'py, PyBytes>,
    Bound<'py, PyBytes>,
    Vec<String>,
)> {
    if !(resolution_m > 0.0 && resolution_m.is_finite()) {
        return Err(err(format!("resolution_m must be positive, got {resolution_m}")));
    }
    let (mut spec, file) = scenario_of(kind, value)?;
    if let Some(s) = seed {
        spec.seed = s;
    }
    let explicit = resolve_named(&spec, run_index, &file).map_err(err)?;
    let s = explicit.spec();
    let current = build_current(&s.currents, &s.current_domain(), &file, &mut |_| {}).map_err(err)?;
    let world = World::build_with(&explicit, current.field.clone()).map_err(err)?;
    let (t0, tf) = (world.t0, world.t_final());
    if let Some((k, t)) =
        times.iter().enumerate().find(|(_, t)| !(t.is_finite() && **t >= t0 - 1e-9 && **t <= tf + 1e-9))
    {
        return Err(err(format!(
            "times_s[{k}] = {t}: the scenario runs from {t0} s to {tf} s (time.start_s, time.end_s)"
        )));
    }
    let (xs, ys) = (axis(world.region.width, resolution_m), axis(world.region.height, resolution_m));
    let total = xs.len().saturating_mul(ys.len()).saturating_mul(times.len().max(1));
    if total > MAX_VALUES {
        return Err(err(format!(
            "{} times × {} × {} nodes = {total} values per field, more than {MAX_VALUES}: give a larger resolution_m or fewer times",
            times.len(),
            xs.len(),
            ys.len()
        )));
    }
    let n = world.vehicles.len();
    if let Some(j) = vehicle.filter(|j| *j >= n) {
        return Err(err(format!("vehicle {j}: the scenario has vehicles 0..{}", n.saturating_sub(1))));
    }
    check_strategy(POTENTIAL_FIELD)?;
    let (e, u_pot, cu, cv) = py.detach(|| {
        let strategy = Registry::builtin().strategy(POTENTIAL_FIELD, "strategy").expect("checked above");
        let potential = vehicle.map(|j| {
            let setup = world.steering_setup(j, run_index);
            strategy.steering(&setup).potential().without(TermKind::BoundaryRepulsion)
        });
        let (mut e, mut u_pot, mut cu, mut cv) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for &t in &times {
            let snapshot = world.network.snapshot(t);
            let situation = Situation {
                t,
                sensors: &snapshot,
                known_obstacles: &world.obstacles,
                others: &[],
                goal: vehicle.and_then(|j| world.vehicles[j].goal),
                current: Vec2::zeros(),
                reading: None,
            };
            for &y in &ys {
                for &x in &xs {
                    let q = Vec2::new(x, y);
                    e.push(snapshot.total_energy(q));
                    if let Some(p) = &potential {
                        u_pot.push(p.value(q, &situation));
                    }
                    let c = world.current.velocity(q, t);
                    cu.push(c.x);
                    cv.push(c.y);
                }
            }
        }
        (e, u_pot, cu, cv)
    });
    let potential = vehicle.map(|_| buffer(py, &u_pot));
    Ok((xs, ys, buffer(py, &e), potential, buffer(py, &cu), buffer(py, &cv), current.notes))
}

/// Adds this module's functions.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(field, m)?)?;
    Ok(())
}
