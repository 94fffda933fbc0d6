//! One simulation (`silentrun run`): the run in memory, its files as text,
//! and its folder written as the command line writes it.

use crate::figures::{options, to_python, write_into, write_plots};
use crate::{check_strategy, err, json_declared, json_sorted, scenario_of, with_overrides};
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use silentrun::currents::build::{BuiltCurrent, build_current};
use silentrun::figures::{FigureOptions, render_run};
use silentrun::output::csv_rows::to_csv;
use silentrun::output::{Existing, RunOutput, StagedFolder, geo};
use silentrun::registry::Registry;
use silentrun::scenario::{ScenarioSpec, resolve_named};
use silentrun::sim::{RunOutcome, World};
use std::path::{Path, PathBuf};

/// Writes a folder as every command does: staged beside `path`, locked, refused when it
/// exists and is not empty unless `force` (then replaced whole), renamed into place at the end.
pub(crate) fn write_staged(
    path: &std::path::Path,
    force: bool,
    write: impl FnOnce(&std::path::Path) -> silentrun::Result<()>,
) -> silentrun::Result<()> {
    let staged = stage(path, force)?;
    write(staged.path())?;
    staged.commit()
}

/// Opens the staging folder of `path` as the command line does before any work: locked,
/// refused when `path` exists and is not empty unless `force`.
pub(crate) fn stage(path: &std::path::Path, force: bool) -> silentrun::Result<StagedFolder> {
    StagedFolder::begin(path, if force { Existing::Replace } else { Existing::Refuse })
}

/// Writes into `staged` (when given) and renames it into place.
pub(crate) fn finish(
    staged: Option<StagedFolder>,
    write: impl FnOnce(&std::path::Path) -> silentrun::Result<()>,
) -> silentrun::Result<()> {
    match staged {
        Some(s) => {
            write(s.path())?;
            s.commit()
        }
        None => Ok(()),
    }
}

/// Simulates run `run_index` of `spec` (with its strategy) in the built `current`, as
/// `silentrun run` does (and `compare --plots` for run 0 of every strategy).
pub(crate) fn simulate_run(
    spec: &ScenarioSpec,
    file: &str,
    current: &BuiltCurrent,
    run_index: u64,
) -> silentrun::Result<(RunOutput, RunOutcome)> {
    let explicit = resolve_named(spec, run_index, file)?;
    let world = World::build_with(&explicit, current.field.clone())?;
    let strategy = world.strategy_in(&Registry::builtin())?;
    RunOutput::simulate(world, strategy, run_index, file, &mut ())
}

/// Writes the run folder `dir` as `silentrun run` does: the data files, then with `plots`
/// every figure into `dir`/figures/ (`--plots`).
pub(crate) fn write_run(run: &RunOutput, dir: &Path, plots: bool) -> silentrun::Result<()> {
    run.write(dir)?;
    if plots {
        write_plots(dir, &render_run(run, &FigureOptions::default())?)?;
    }
    Ok(())
}

/// A simulated run: what `silentrun run` writes, held in memory.
#[pyclass(frozen, module = "silentrun._native")]
pub struct NativeRun {
    run: RunOutput,
    notes: Vec<String>,
}

#[pymethods]
impl NativeRun {
    /// trajectories.csv.
    fn trajectories_csv(&self) -> String {
        to_csv(self.run.records())
    }

    /// sensors.csv.
    fn sensors_csv(&self) -> String {
        to_csv(&self.run.sensor_records())
    }

    /// obstacles.csv.
    fn obstacles_csv(&self) -> String {
        to_csv(&self.run.obstacle_records())
    }

    /// metrics.json (keys sorted).
    fn metrics_json(&self) -> PyResult<String> {
        json_sorted(&self.run.metrics)
    }

    /// currents.json: the current field as plain data.
    fn currents_json(&self) -> PyResult<String> {
        json_declared(&self.run.world.current.model())
    }

    /// run.geojson, when the scenario places S on the Earth (else None).
    fn geojson(&self) -> PyResult<Option<String>> {
        geo::run_geojson(&self.run).map(|g| serde_json::to_string(&g).map(|t| t + "\n").map_err(err)).transpose()
    }

    /// scenario.resolved.toml: the run's explicit scenario.
    fn scenario_toml(&self) -> String {
        self.run.world.spec.to_toml()
    }

    /// What building the current field reported (data used, fit), as `silentrun run` prints.
    fn notes(&self) -> Vec<String> {
        self.notes.clone()
    }

    /// Writes the run folder at `path`, the files `silentrun run --out PATH` writes (with
    /// `plots`, its figures/ as `--plots`).
    #[pyo3(signature = (path, force=false, plots=false))]
    fn write(&self, py: Python<'_>, path: PathBuf, force: bool, plots: bool) -> PyResult<()> {
        py.detach(|| write_staged(&path, force, |dir| write_run(&self.run, dir, plots))).map_err(err)
    }

    /// The run's figures as `silentrun plot RUN` draws them (options as its flags; None: the
    /// default), as (file name, bytes); with `out`, also written into that folder.
    #[pyo3(signature = (kinds=None, times=None, vehicle=0, formats=None, width_px=1200, out=None, force=false))]
    #[allow(clippy::too_many_arguments)]
    fn figures<'py>(
        &self,
        py: Python<'py>,
        kinds: Option<String>,
        times: Option<String>,
        vehicle: usize,
        formats: Option<String>,
        width_px: u32,
        out: Option<PathBuf>,
        force: bool,
    ) -> PyResult<Vec<(String, Bound<'py, PyBytes>)>> {
        let opts = options(kinds.as_deref(), times.as_deref(), vehicle, formats.as_deref(), width_px)?;
        let figures = py
            .detach(|| -> silentrun::Result<_> {
                let figures = render_run(&self.run, &opts)?;
                if let Some(dir) = &out {
                    write_into(dir, &figures, force)?;
                }
                Ok(figures)
            })
            .map_err(err)?;
        Ok(to_python(py, figures))
    }
}

/// Simulates run `run_index` of a scenario with its (or `strategy`'s) strategy, as `silentrun run`;
/// with `out`, writes the run folder there (staged before the simulation, as `--out`, so that a
/// folder that cannot be written is refused before the work; `plots` adds its figures/, as
/// `--plots`).
#[pyfunction]
#[pyo3(signature = (kind, value, strategy=None, seed=None, run_index=0, vehicle=None, paper_terms=false, out=None, force=false, plots=false))]
#[allow(clippy::too_many_arguments)]
fn run(
    py: Python<'_>,
    kind: &str,
    value: &str,
    strategy: Option<String>,
    seed: Option<u64>,
    run_index: u64,
    vehicle: Option<String>,
    paper_terms: bool,
    out: Option<PathBuf>,
    force: bool,
    plots: bool,
) -> PyResult<NativeRun> {
    let (mut spec, file) = with_overrides(scenario_of(kind, value)?, seed, vehicle.as_deref(), paper_terms)?;
    if let Some(s) = strategy {
        check_strategy(&s)?;
        spec.planner.strategy = s;
    }
    let staged = out.map(|p| stage(&p, force)).transpose().map_err(err)?;
    py.detach(|| -> silentrun::Result<NativeRun> {
        let current = build_current(&spec.currents, &spec.current_domain(), &file, &mut |_| {})?;
        let (run, _) = simulate_run(&spec, &file, &current, run_index)?;
        finish(staged, |dir| write_run(&run, dir, plots))?;
        Ok(NativeRun { run, notes: current.notes })
    })
    .map_err(err)
}

/// Reads a run folder written by `silentrun run` (checked against its manifest).
#[pyfunction]
fn load_run(py: Python<'_>, path: PathBuf) -> PyResult<NativeRun> {
    py.detach(|| RunOutput::load(&path)).map(|run| NativeRun { run, notes: Vec::new() }).map_err(err)
}

/// Adds this module's functions and classes.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<NativeRun>()?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(load_run, m)?)?;
    Ok(())
}
