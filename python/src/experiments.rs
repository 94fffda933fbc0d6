//! Experiments over many runs: `silentrun compare` (Table I, optionally with
//! the optimal references) and `silentrun sweep`.

use crate::figures::{options, to_python, write_into, write_plots};
use crate::runs::{finish, simulate_run, stage, write_run, write_staged};
use crate::{err, json_declared, pool, scenario_of, with_overrides};
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use silentrun::currents::build::build_current;
use silentrun::experiment::{
    SweepAxis, check_optimal_request, compare_in, optimal_gaps, strategies_named, sweep as run_sweep, with_value,
};
use silentrun::figures::{FigureOptions, render_compare};
use silentrun::optimal::reference::ReferenceOptions;
use silentrun::output::CompareOutput;
use silentrun::output::documents::sweep_files;
use silentrun::registry::Registry;
use std::path::{Path, PathBuf};

/// A finished compare: what `silentrun compare` writes, held in memory.
#[pyclass(frozen, module = "silentrun._native")]
pub struct NativeCompare {
    output: CompareOutput,
    /// The scenario's name in messages and outputs (the run folders of `plots`).
    file: String,
}

impl NativeCompare {
    /// The compare of `output`, of the scenario named `file`.
    pub(crate) fn from_output(output: CompareOutput, file: String) -> Self {
        Self { output, file }
    }
}

/// Writes the compare folder `dir` as `silentrun compare` does: the report's files, then with
/// `plots` (`--plots`) the comparison figure into `dir`/figures/ and run 0 of every strategy,
/// simulated again with its trajectories, as the run folder `dir`/runs/STRATEGY/ with all its
/// figures (checked to give the metrics the compare has).
fn write_compare(output: &CompareOutput, file: &str, dir: &Path, plots: bool) -> silentrun::Result<()> {
    output.write(dir)?;
    if !plots {
        return Ok(());
    }
    write_plots(dir, &render_compare(output, &FigureOptions::default())?)?;
    let spec = &output.spec;
    let current = build_current(&spec.currents, &spec.current_domain(), file, &mut |_| {})?;
    for (s, summary) in output.report.strategies.iter().zip(&output.report.per_run[0].outcomes) {
        let mut with = spec.clone();
        with.planner.strategy = s.clone();
        let (run, again) = simulate_run(&with, file, &current, 0)?;
        if again.fleet != summary.fleet {
            return Err(silentrun::Error::Data {
                file: file.to_string(),
                message: format!("internal error: run 0 of {s} gave different metrics when replayed; please report it"),
            });
        }
        write_run(&run, &dir.join("runs").join(s), true)?;
    }
    Ok(())
}

#[pymethods]
impl NativeCompare {
    /// compare.json.
    fn report_json(&self) -> PyResult<String> {
        json_declared(&self.output.report)
    }

    /// optimal.json (None without `optimal=True`).
    fn optimal_json(&self) -> PyResult<Option<String>> {
        self.output.optimal.as_ref().map(json_declared).transpose()
    }

    /// compare.md: the report (and the optimal gaps) as Markdown tables.
    fn markdown(&self) -> String {
        self.output.markdown()
    }

    /// Each run's explicit scenario as TOML (scenarios/run-NNN.resolved.toml), in run order.
    fn run_scenarios_toml(&self) -> Vec<String> {
        self.output.report.scenarios.iter().map(|s| s.to_toml()).collect()
    }

    /// Writes the compare folder at `path`, the files `silentrun compare --out PATH` writes
    /// (with `plots`, its figures and run folders as `--plots`; no replays).
    #[pyo3(signature = (path, force=false, plots=false))]
    fn write(&self, py: Python<'_>, path: PathBuf, force: bool, plots: bool) -> PyResult<()> {
        py.detach(|| write_staged(&path, force, |dir| write_compare(&self.output, &self.file, dir, plots))).map_err(err)
    }

    /// The comparison figure as `silentrun plot COMPARE` draws it (`formats`, `width_px` as
    /// `--format`, `--width`), as (file name, bytes); with `out`, also written into that folder.
    #[pyo3(signature = (formats=None, width_px=1200, out=None, force=false))]
    fn figures<'py>(
        &self,
        py: Python<'py>,
        formats: Option<String>,
        width_px: u32,
        out: Option<PathBuf>,
        force: bool,
    ) -> PyResult<Vec<(String, Bound<'py, PyBytes>)>> {
        let opts = options(Some("compare"), None, 0, formats.as_deref(), width_px)?;
        let figures = py
            .detach(|| -> silentrun::Result<_> {
                let figures = render_compare(&self.output, &opts)?;
                if let Some(dir) = &out {
                    write_into(dir, &figures, force)?;
                }
                Ok(figures)
            })
            .map_err(err)?;
        Ok(to_python(py, figures))
    }
}

/// The Table I experiment, as `silentrun compare`: `runs` draws × `strategies` (all when empty).
#[pyfunction]
/// With `out`, writes the compare folder there (staged before the simulations, as `--out`;
/// `plots` adds its figures and run folders, as `--plots`).
#[pyo3(signature = (kind, value, runs=5, seed=None, strategies=Vec::new(), vehicle=None, paper_terms=false, optimal=false, jobs=None, out=None, force=false, plots=false))]
#[allow(clippy::too_many_arguments)]
fn compare(
    py: Python<'_>,
    kind: &str,
    value: &str,
    runs: usize,
    seed: Option<u64>,
    strategies: Vec<String>,
    vehicle: Option<String>,
    paper_terms: bool,
    optimal: bool,
    jobs: Option<usize>,
    out: Option<PathBuf>,
    force: bool,
    plots: bool,
) -> PyResult<NativeCompare> {
    let (spec, file) = with_overrides(scenario_of(kind, value)?, seed, vehicle.as_deref(), paper_terms)?;
    let registry = Registry::builtin();
    let chosen = strategies_named(&registry, &strategies, &file).map_err(err)?;
    if runs < 1 {
        return Err(err("runs must be at least 1"));
    }
    let options = ReferenceOptions::default();
    if optimal {
        check_optimal_request(&spec, options).map_err(err)?;
    }
    let pool = pool(jobs)?;
    let staged = out.map(|p| stage(&p, force)).transpose().map_err(err)?;
    py.detach(|| -> silentrun::Result<NativeCompare> {
        let report = pool.install(|| compare_in(&registry, &spec, &file, runs, &chosen, &|| {}))?;
        let optimal = if optimal { Some(pool.install(|| optimal_gaps(&spec, &file, &report, options))?) } else { None };
        let output = CompareOutput::new(spec.clone(), report, optimal);
        finish(staged, |dir| pool.install(|| write_compare(&output, &file, dir, plots)))?;
        Ok(NativeCompare { output, file })
    })
    .map_err(err)
}

/// A weight sweep, as `silentrun sweep`: `axes` are `--set` texts (`PATH=V1,V2`,
/// `PATH=log:LO:HI:N`, `PATH=lin:LO:HI:N`). Returns the files of `silentrun sweep`
/// (sweep.json, sweep.csv, scenario.toml) as (name, text); the figures are not drawn.
#[pyfunction]
#[pyo3(signature = (kind, value, axes, runs=10, seed=None, strategies=Vec::new(), vehicle=None, paper_terms=false, jobs=None))]
#[allow(clippy::too_many_arguments)]
fn sweep(
    py: Python<'_>,
    kind: &str,
    value: &str,
    axes: Vec<String>,
    runs: usize,
    seed: Option<u64>,
    strategies: Vec<String>,
    vehicle: Option<String>,
    paper_terms: bool,
    jobs: Option<usize>,
) -> PyResult<Vec<(String, String)>> {
    if runs < 1 {
        return Err(err("runs must be at least 1"));
    }
    if axes.is_empty() {
        return Err(err("axes: give at least one swept parameter, e.g. {\"planner.w_exposure\": [300, 1000]}"));
    }
    let (spec, file) = with_overrides(scenario_of(kind, value)?, seed, vehicle.as_deref(), paper_terms)?;
    let registry = Registry::builtin();
    let names = if strategies.is_empty() {
        vec!["potential-field".to_string(), "minimum-energy".to_string()]
    } else {
        strategies
    };
    let chosen = strategies_named(&registry, &names, &file).map_err(err)?;
    let axes: Vec<SweepAxis> = axes
        .iter()
        .map(|a| SweepAxis::parse(a).map_err(|e| err(format!("axes: `{a}`: {e}"))))
        .collect::<PyResult<_>>()?;
    // Every value of every axis must make a valid scenario: refuse a typo before any work.
    for axis in &axes {
        for &v in &axis.values {
            with_value(&spec, &axis.path, v, &registry).map_err(err)?;
        }
    }
    let pool = pool(jobs)?;
    let report =
        py.detach(|| pool.install(|| run_sweep(&registry, &spec, &file, &axes, runs, &chosen, &|| {}))).map_err(err)?;
    let files = sweep_files(&spec, &report).map_err(err)?;
    Ok(files.into_iter().map(|(n, t)| (n.to_string(), t)).collect())
}

/// Adds this module's functions and classes.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<NativeCompare>()?;
    m.add_function(wrap_pyfunction!(compare, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    Ok(())
}
