//! The pieces of a campaign spread over many workers (`silentrun.dask`):
//! one shard of a compare, run anywhere, hands back its kept simulations and
//! references as JSON; the compare on the union of all shards, run where the
//! results are gathered, computes nothing and gives the bytes of one whole
//! compare (the same split as `compare --shard I/N` and `silentrun merge`).
//! A sweep spreads by points: each point's compare anywhere, the report
//! (and its Pareto front) assembled from them.

use crate::experiments::NativeCompare;
use crate::{err, json_declared, scenario_of, with_overrides};
use pyo3::prelude::*;
use silentrun::experiment::{
    CompareReport, ReferenceStore, RunStore, Shard, Solved, SweepAxis, check_optimal_request, compare_in,
    compare_resumable, compare_shard, optimal_gaps_resumable, optimal_shard, strategies_named, sweep_grid,
    sweep_report,
};
use silentrun::optimal::reference::ReferenceOptions;
use silentrun::output::CompareOutput;
use silentrun::output::documents::sweep_files;
use silentrun::registry::Registry;
use silentrun::sim::RunOutcome;
use std::collections::BTreeMap;
use std::sync::Mutex;

/// Kept work in memory, keyed `run/NNN/STRATEGY` and `reference/NAME`.
/// `complete`: a merge's store, where a miss is an error, not a computation.
struct MemoryStore {
    entries: Mutex<BTreeMap<String, String>>,
    complete: bool,
}

impl MemoryStore {
    fn run_key(run: usize, strategy: &str) -> String {
        format!("run/{run:03}/{strategy}")
    }

    fn get(&self, key: &str) -> silentrun::Result<Option<String>> {
        match self.entries.lock().expect("the store's lock").get(key) {
            Some(v) => Ok(Some(v.clone())),
            None if self.complete => Err(silentrun::Error::Data {
                file: "silentrun.dask".into(),
                message: format!("{key} is in none of the gathered shards; compute every shard of the compare"),
            }),
            None => Ok(None),
        }
    }

    fn put(&self, key: String, value: String) {
        self.entries.lock().expect("the store's lock").insert(key, value);
    }
}

fn parse<T: serde::de::DeserializeOwned>(key: &str, text: &str) -> silentrun::Result<T> {
    serde_json::from_str(text).map_err(|e| silentrun::Error::Data {
        file: key.to_string(),
        message: format!("not kept work of a shard: {e}"),
    })
}

fn json<T: serde::Serialize>(v: &T) -> String {
    serde_json::to_string(v).expect("kept work serialises")
}

impl RunStore for MemoryStore {
    fn finished(&self, run: usize, strategy: &str) -> silentrun::Result<Option<RunOutcome>> {
        let key = Self::run_key(run, strategy);
        self.get(&key)?.map(|t| parse(&key, &t)).transpose()
    }
    fn keep(&self, run: usize, strategy: &str, outcome: &RunOutcome) -> silentrun::Result<()> {
        self.put(Self::run_key(run, strategy), json(outcome));
        Ok(())
    }
}

impl ReferenceStore for MemoryStore {
    fn solved(&self, name: &str) -> silentrun::Result<Option<Solved>> {
        let key = format!("reference/{name}");
        self.get(&key)?.map(|t| parse(&key, &t)).transpose()
    }
    fn keep_solved(&self, name: &str, values: &[Option<(f64, f64)>]) -> silentrun::Result<()> {
        self.put(format!("reference/{name}"), json(&values));
        Ok(())
    }
}

/// Shard `number` (1 to `count`) of the compare: its kept work as (key, JSON) pairs.
#[pyfunction]
#[pyo3(signature = (kind, value, number, count, runs=5, seed=None, strategies=Vec::new(), vehicle=None, paper_terms=false, optimal=false))]
#[allow(clippy::too_many_arguments)]
fn compare_shard_work(
    py: Python<'_>,
    kind: &str,
    value: &str,
    number: usize,
    count: usize,
    runs: usize,
    seed: Option<u64>,
    strategies: Vec<String>,
    vehicle: Option<String>,
    paper_terms: bool,
    optimal: bool,
) -> PyResult<Vec<(String, String)>> {
    let (spec, file) = with_overrides(scenario_of(kind, value)?, seed, vehicle.as_deref(), paper_terms)?;
    if runs < 1 {
        return Err(err("runs must be at least 1"));
    }
    let shard = Shard::parse(&format!("{number}/{count}")).map_err(err)?;
    let registry = Registry::builtin();
    let chosen = strategies_named(&registry, &strategies, &file).map_err(err)?;
    let options = ReferenceOptions::default();
    if optimal {
        check_optimal_request(&spec, options).map_err(err)?;
    }
    let store = MemoryStore { entries: Mutex::new(BTreeMap::new()), complete: false };
    py.detach(|| -> silentrun::Result<()> {
        let per_run = compare_shard(&registry, &spec, &file, runs, &chosen, shard, &|| {}, &store)?;
        if optimal {
            optimal_shard(&spec, &file, &per_run, options, &|| {}, &store)?;
        }
        Ok(())
    })
    .map_err(err)?;
    Ok(store.entries.into_inner().expect("the store's lock").into_iter().collect())
}

/// The compare on the gathered work of all its shards (nothing is computed).
#[pyfunction]
#[pyo3(signature = (kind, value, work, runs=5, seed=None, strategies=Vec::new(), vehicle=None, paper_terms=false, optimal=false))]
#[allow(clippy::too_many_arguments)]
fn compare_from_work(
    py: Python<'_>,
    kind: &str,
    value: &str,
    work: Vec<(String, String)>,
    runs: usize,
    seed: Option<u64>,
    strategies: Vec<String>,
    vehicle: Option<String>,
    paper_terms: bool,
    optimal: bool,
) -> PyResult<NativeCompare> {
    let (spec, file) = with_overrides(scenario_of(kind, value)?, seed, vehicle.as_deref(), paper_terms)?;
    let registry = Registry::builtin();
    let chosen = strategies_named(&registry, &strategies, &file).map_err(err)?;
    let store = MemoryStore { entries: Mutex::new(work.into_iter().collect()), complete: true };
    py.detach(|| -> silentrun::Result<NativeCompare> {
        let report = compare_resumable(&registry, &spec, &file, runs, &chosen, &|| {}, &store)?;
        let optimal = if optimal {
            Some(optimal_gaps_resumable(&spec, &file, &report, ReferenceOptions::default(), &|| {}, &store)?)
        } else {
            None
        };
        Ok(NativeCompare::from_output(CompareOutput::new(spec.clone(), report, optimal), file.clone()))
    })
    .map_err(err)
}

/// The sweep's points: how many there are (each a compare for `sweep_point`).
#[pyfunction]
#[pyo3(signature = (kind, value, axes, seed=None, strategies=Vec::new(), vehicle=None, paper_terms=false))]
fn sweep_point_count(
    kind: &str,
    value: &str,
    axes: Vec<String>,
    seed: Option<u64>,
    strategies: Vec<String>,
    vehicle: Option<String>,
    paper_terms: bool,
) -> PyResult<usize> {
    Ok(sweep_setup((kind, value), &axes, seed, strategies, vehicle.as_deref(), paper_terms)?.grid.len())
}

/// What every sweep function rebuilds from its arguments: the scenario, the
/// strategies, the axes and the grid's points (values and scenarios).
struct SweepSetup {
    file: String,
    spec: silentrun::scenario::ScenarioSpec,
    registry: Registry,
    chosen: Vec<std::sync::Arc<dyn silentrun::planner::Strategy>>,
    axes: Vec<SweepAxis>,
    grid: Vec<(Vec<f64>, silentrun::scenario::ScenarioSpec)>,
}

fn sweep_setup(
    (kind, value): (&str, &str),
    axes: &[String],
    seed: Option<u64>,
    strategies: Vec<String>,
    vehicle: Option<&str>,
    paper_terms: bool,
) -> PyResult<SweepSetup> {
    let (spec, file) = with_overrides(scenario_of(kind, value)?, seed, vehicle, paper_terms)?;
    let registry = Registry::builtin();
    let chosen = strategies_named(&registry, &sweep_strategies(strategies), &file).map_err(err)?;
    let axes = parse_axes(axes)?;
    let grid = sweep_grid(&registry, &spec, &file, &axes, &chosen).map_err(err)?;
    Ok(SweepSetup { file, spec, registry, chosen, axes, grid })
}

/// The sweep's default strategies, as `silentrun sweep`.
fn sweep_strategies(strategies: Vec<String>) -> Vec<String> {
    if strategies.is_empty() { vec!["potential-field".into(), "minimum-energy".into()] } else { strategies }
}

fn parse_axes(axes: &[String]) -> PyResult<Vec<SweepAxis>> {
    if axes.is_empty() {
        return Err(err("axes: give at least one swept parameter, e.g. {\"planner.w_exposure\": [300, 1000]}"));
    }
    axes.iter().map(|a| SweepAxis::parse(a).map_err(|e| err(format!("axes: `{a}`: {e}")))).collect()
}

/// The compare at point `index` of the sweep: compare.json's report.
#[pyfunction]
#[pyo3(signature = (kind, value, axes, index, runs=10, seed=None, strategies=Vec::new(), vehicle=None, paper_terms=false))]
#[allow(clippy::too_many_arguments)]
fn sweep_point(
    py: Python<'_>,
    kind: &str,
    value: &str,
    axes: Vec<String>,
    index: usize,
    runs: usize,
    seed: Option<u64>,
    strategies: Vec<String>,
    vehicle: Option<String>,
    paper_terms: bool,
) -> PyResult<String> {
    let s = sweep_setup((kind, value), &axes, seed, strategies, vehicle.as_deref(), paper_terms)?;
    let (_, point) = s.grid.get(index).ok_or_else(|| err(format!("point {index}: the sweep has {}", s.grid.len())))?;
    let report = py.detach(|| compare_in(&s.registry, point, &s.file, runs, &s.chosen, &|| {})).map_err(err)?;
    json_declared(&report)
}

/// The sweep's files from every point's report (in point order), as `silentrun sweep` writes them.
#[pyfunction]
#[pyo3(signature = (kind, value, axes, reports, runs=10, seed=None, strategies=Vec::new(), vehicle=None, paper_terms=false))]
#[allow(clippy::too_many_arguments)]
fn sweep_from_points(
    kind: &str,
    value: &str,
    axes: Vec<String>,
    reports: Vec<String>,
    runs: usize,
    seed: Option<u64>,
    strategies: Vec<String>,
    vehicle: Option<String>,
    paper_terms: bool,
) -> PyResult<Vec<(String, String)>> {
    let SweepSetup { spec, chosen, axes, grid, .. } =
        sweep_setup((kind, value), &axes, seed, strategies, vehicle.as_deref(), paper_terms)?;
    let grid: Vec<Vec<f64>> = grid.into_iter().map(|(v, _)| v).collect();
    if reports.len() != grid.len() {
        return Err(err(format!("{} point reports for a sweep of {} points", reports.len(), grid.len())));
    }
    let reports: Vec<CompareReport> = reports
        .iter()
        .enumerate()
        .map(|(k, t)| serde_json::from_str(t).map_err(|e| err(format!("point {k}: not a compare report: {e}"))))
        .collect::<PyResult<_>>()?;
    let names = chosen.iter().map(|s| s.name().to_string()).collect();
    let report = sweep_report(&spec, &axes, runs, names, grid, reports);
    let files = sweep_files(&spec, &report).map_err(err)?;
    Ok(files.into_iter().map(|(n, t)| (n.to_string(), t)).collect())
}

/// Adds this module's functions.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(compare_shard_work, m)?)?;
    m.add_function(wrap_pyfunction!(compare_from_work, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_point_count, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_point, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_from_points, m)?)?;
    Ok(())
}
