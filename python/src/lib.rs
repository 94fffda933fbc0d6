//! `silentrun._native`: the native layer of the `silentrun` Python package.
//!
//! Thin by design: every function calls the `silentrun` library as the
//! command-line tool does (`crates/silentrun-cli` is the reference for what
//! each one computes) and hands back plain data — JSON text from the
//! library's own serde types, CSV text from its `output::csv_rows` records,
//! or flat native-endian f64 buffers (`bytes`) for NumPy. The Python package
//! (`python/silentrun/`) turns them into dicts, DataFrames and arrays.
//!
//! Simulations, fits and solves run with the GIL released
//! ([`Python::detach`], formerly `allow_threads`), so other Python threads
//! keep running. Every library error becomes `silentrun.SilentrunError` (a
//! `ValueError`) carrying the library's message unchanged.

use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use silentrun::registry::Registry;
use silentrun::scenario::{DEFAULT_SCENARIO_NAME, ScenarioSpec};
use std::path::Path;

mod currents;
mod distributed;
mod experiments;
mod field;
mod figures;
mod references;
mod runs;

create_exception!(
    silentrun,
    SilentrunError,
    PyValueError,
    "A scenario, data file, argument or output folder that silentrun refuses; the message names the file, the field and the fix."
);

/// The Python exception carrying `e`'s message.
pub(crate) fn err(e: impl std::fmt::Display) -> PyErr {
    SilentrunError::new_err(e.to_string())
}

/// Name of a scenario given as TOML text, in messages.
pub(crate) const TOML_NAME: &str = "<scenario TOML text>";
/// Name of a scenario given as a Python dict, in messages.
pub(crate) const DICT_NAME: &str = "<scenario dict>";

/// Reads a scenario as the Python layer passes it: `kind` is `default` (the
/// built-in one), `path` (a TOML file, relative data paths anchored at its
/// folder, as `silentrun` does), `toml` (TOML text) or `json` (the dict, as
/// JSON, written as TOML and parsed: the library's own checks and messages).
/// Returns the scenario and its name in messages and outputs (a path as given).
pub(crate) fn scenario_of(kind: &str, value: &str) -> PyResult<(ScenarioSpec, String)> {
    match kind {
        "default" => Ok((ScenarioSpec::paper_default(), DEFAULT_SCENARIO_NAME.to_string())),
        "path" => Ok((ScenarioSpec::load(Path::new(value)).map_err(err)?, value.to_string())),
        "toml" => Ok((ScenarioSpec::from_toml_str(value, TOML_NAME).map_err(err)?, TOML_NAME.to_string())),
        "json" => {
            let tree: serde_json::Value =
                serde_json::from_str(value).map_err(|e| err(format!("{DICT_NAME}: not a scenario dict: {e}")))?;
            let text = toml::to_string(&tree).map_err(|e| {
                err(format!(
                    "{DICT_NAME}: cannot be written as TOML ({e}); give tables, lists, numbers, strings and booleans"
                ))
            })?;
            Ok((ScenarioSpec::from_toml_str(&text, DICT_NAME).map_err(err)?, DICT_NAME.to_string()))
        }
        other => Err(err(format!("internal error: unknown scenario kind `{other}`"))),
    }
}

/// What `silentrun run` / `compare` may override in a scenario (their `--seed`,
/// `--vehicle` and `--paper-terms`), applied as the command line applies them.
pub(crate) fn with_overrides(
    (mut spec, file): (ScenarioSpec, String),
    seed: Option<u64>,
    vehicle: Option<&str>,
    paper_terms: bool,
) -> PyResult<(ScenarioSpec, String)> {
    if let Some(s) = seed {
        spec.seed = s;
    }
    if let Some(v) = vehicle {
        Registry::builtin().vehicle_model(v, "vehicle").map_err(|e| err(format!("{}; {}", e.problem, e.fix)))?;
        spec.vehicles.vehicle = v.to_string();
    }
    if paper_terms {
        spec.planner.use_paper_terms_only();
    }
    Ok((spec, file))
}

/// A registered strategy's name, or the library's message listing them.
pub(crate) fn check_strategy(name: &str) -> PyResult<()> {
    Registry::builtin().strategy(name, "strategy").map(|_| ()).map_err(|e| err(format!("{}; {}", e.problem, e.fix)))
}

/// Pretty JSON with a final newline, keys as the type declares them
/// (`output::KeyOrder::Declared`, as compare.json and breach.json).
pub(crate) fn json_declared<T: serde::Serialize>(value: &T) -> PyResult<String> {
    serde_json::to_string_pretty(value).map(|t| t + "\n").map_err(err)
}

/// Pretty JSON with a final newline, keys sorted at every level
/// (`output::KeyOrder::Sorted`, as metrics.json and optimal.json).
pub(crate) fn json_sorted<T: serde::Serialize>(value: &T) -> PyResult<String> {
    serde_json::to_value(value).and_then(|v| serde_json::to_string_pretty(&v)).map(|t| t + "\n").map_err(err)
}

/// A worker pool of `jobs` threads (all cores when None), as `--jobs`.
pub(crate) fn pool(jobs: Option<usize>) -> PyResult<rayon::ThreadPool> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(j) = jobs {
        if j == 0 {
            return Err(err("jobs must be at least 1 (or None: all cores)"));
        }
        b = b.num_threads(j);
    }
    b.build().map_err(|e| err(format!("cannot start the worker threads: {e}")))
}

/// Reads a flat buffer of native-endian f64 (`numpy.ndarray.tobytes()` of float64).
pub(crate) fn floats(bytes: &[u8], name: &str) -> PyResult<Vec<f64>> {
    if bytes.len() % 8 != 0 {
        return Err(err(format!("internal error: {name} is {} bytes, not whole f64 values", bytes.len())));
    }
    Ok(bytes.chunks_exact(8).map(|c| f64::from_ne_bytes(c.try_into().expect("8 bytes"))).collect())
}

/// A flat native-endian f64 buffer for `numpy.frombuffer`.
pub(crate) fn buffer<'py>(py: Python<'py>, values: &[f64]) -> Bound<'py, PyBytes> {
    let mut out = Vec::with_capacity(values.len() * 8);
    for v in values {
        out.extend_from_slice(&v.to_ne_bytes());
    }
    PyBytes::new(py, &out)
}

/// The built-in default scenario as JSON (the TOML schema's keys).
#[pyfunction]
fn default_scenario_json() -> PyResult<String> {
    json_declared(&ScenarioSpec::paper_default())
}

/// The built-in default scenario as commented TOML (what `silentrun scenario` prints).
#[pyfunction]
fn default_scenario_toml() -> &'static str {
    silentrun::scenario::DEFAULT_SCENARIO_TOML
}

/// Reads and validates a scenario (see `scenario_of`); returns it as JSON.
#[pyfunction]
fn scenario_json(kind: &str, value: &str) -> PyResult<String> {
    json_declared(&scenario_of(kind, value)?.0)
}

/// Reads and validates a scenario; returns it as TOML (`ScenarioSpec::to_toml`).
#[pyfunction]
fn scenario_toml(kind: &str, value: &str) -> PyResult<String> {
    Ok(scenario_of(kind, value)?.0.to_toml())
}

/// The registered strategies, in compare's order.
#[pyfunction]
fn strategy_names() -> Vec<String> {
    Registry::builtin().strategies().iter().map(|s| s.name().to_string()).collect()
}

/// The library's version.
#[pyfunction]
fn version() -> &'static str {
    silentrun::VERSION
}

/// The module `silentrun._native`.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("SilentrunError", m.py().get_type::<SilentrunError>())?;
    m.add_function(wrap_pyfunction!(default_scenario_json, m)?)?;
    m.add_function(wrap_pyfunction!(default_scenario_toml, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_json, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_toml, m)?)?;
    m.add_function(wrap_pyfunction!(strategy_names, m)?)?;
    m.add_function(wrap_pyfunction!(version, m)?)?;
    runs::register(m)?;
    experiments::register(m)?;
    references::register(m)?;
    currents::register(m)?;
    field::register(m)?;
    distributed::register(m)?;
    Ok(())
}
