"""Simulations and experiments: ``run``, ``compare`` and ``sweep``, as the command line computes them."""

from __future__ import annotations

import json
import os
from functools import cached_property
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

import pandas as pd

from . import _native
from ._common import Scenario, SilentrunError, frame, names, source, write_text_folder

#: Columns of trajectories.csv (units in the names).
TRAJECTORY_COLUMNS = (
    "t_s,vehicle,x_m,y_m,lon_deg,lat_deg,course_deg,ground_speed_mps,vx_mps,vy_mps,current_u_mps,"
    "current_v_mps,e_tot,e_noisy,detection,escaping,known_obstacles,moving,rpm,rudder_deg,u_mps,v_mps,r_deg_s"
).split(",")


#: Integer columns of trajectories.csv (the vehicle index, counts and 0/1 flags).
TRAJECTORY_INTS = ("vehicle", "detection", "escaping", "known_obstacles", "moving")


#: The per-vehicle columns shown first (the rest follow in the report's order).
_FIRST = ("vehicle", "arrived", "exposure_e_m", "power_m2_per_s", "detected", "detection_time_s", "path_length_m")


#: Figures as drawn by the library: file name (``paths.png``, ``compare.svg``, …) -> the encoded
#: image, in the order the library draws them.
Figures = Dict[str, bytes]


def _listed(value: Union[None, str, Iterable[Any]]) -> Optional[str]:
    """A comma-separated list as the command line's flags take it (None: the flag's default)."""
    if value is None or isinstance(value, str):
        return value
    return ",".join(str(v) for v in value)


def _times_text(times: Union[None, str, Iterable[Any]]) -> Optional[str]:
    """``--times``: numbers are seconds; strings as the flag takes them (``2.5h``, ``30min``, ``900s``)."""
    if times is None or isinstance(times, str):
        return times
    return ",".join(t if isinstance(t, str) else repr(float(t)) for t in times)


def _vehicle_rows(vehicles: Sequence[Mapping[str, Any]]) -> List[Dict[str, Any]]:
    """Per-vehicle metrics flattened (vehicle, arrived, exposure, power, detected first): ``outcome``
    becomes its status and ``outcome_reason``."""
    rows = []
    for v in vehicles:
        row = {k: v[k] for k in _FIRST if k in v}
        row.update((k, val) for k, val in v.items() if k != "outcome" and k not in row)
        outcome = v.get("outcome") or {}
        row["outcome"] = outcome.get("status")
        row["outcome_reason"] = outcome.get("reason")
        rows.append(row)
    return rows


class RunResult:
    """One simulation: the data of the run folder ``silentrun run`` writes.

    Attributes are computed from the library's own files on first use:
    ``trajectories``, ``sensors``, ``obstacles`` (DataFrames of the CSV files,
    units in the column names), ``metrics`` (metrics.json as a dict),
    ``fleet`` (its fleet totals), ``vehicles`` (a DataFrame of per-vehicle
    metrics), ``currents`` (currents.json), ``geojson`` (run.geojson or None),
    ``scenario`` (the resolved, explicit scenario as a dict).
    """

    def __init__(self, native: "_native.NativeRun") -> None:
        self._native = native

    @cached_property
    def trajectories(self) -> pd.DataFrame:
        """trajectories.csv: one row per vehicle and planner step (see the README's *Output files*)."""
        return frame(self._native.trajectories_csv(), TRAJECTORY_COLUMNS, TRAJECTORY_INTS)

    @cached_property
    def sensors(self) -> pd.DataFrame:
        """sensors.csv: each sensor's model (k, alpha, noise_sigma) and path waypoints (t_s, x_m, y_m)."""
        return frame(self._native.sensors_csv(), ints=("sensor",))

    @cached_property
    def obstacles(self) -> pd.DataFrame:
        """obstacles.csv: every obstacle's vertices (obstacle, vertex, x_m, y_m), counter-clockwise."""
        return frame(self._native.obstacles_csv(), ints=("obstacle", "vertex"))

    @cached_property
    def metrics(self) -> Dict[str, Any]:
        """metrics.json: scenario, seed, run, strategy, the fleet and every vehicle."""
        return json.loads(self._native.metrics_json())

    @property
    def fleet(self) -> Dict[str, Any]:
        """The fleet totals (exposure_mean_e_m, power_paper_km2_per_s, detections, arrivals, …)."""
        return self.metrics["fleet"]

    @cached_property
    def vehicles(self) -> pd.DataFrame:
        """Per-vehicle metrics, one row per vehicle (``outcome`` is arrived / time-limit / no-goal)."""
        return pd.DataFrame(_vehicle_rows(self.metrics["vehicles"]))

    @cached_property
    def currents(self) -> Dict[str, Any]:
        """currents.json: the current field as plain data."""
        return json.loads(self._native.currents_json())

    @cached_property
    def geojson(self) -> Optional[Dict[str, Any]]:
        """run.geojson (WGS84) when the scenario places S on the Earth, else None."""
        text = self._native.geojson()
        return None if text is None else json.loads(text)

    @cached_property
    def scenario(self) -> Dict[str, Any]:
        """The run's explicit scenario (scenario.resolved.toml) as a dict."""
        return json.loads(_native.scenario_json("toml", self.scenario_toml))

    @property
    def scenario_toml(self) -> str:
        """scenario.resolved.toml: running it again gives the same run."""
        return self._native.scenario_toml()

    @property
    def notes(self) -> List[str]:
        """What building the current field reported (data used, fit)."""
        return list(self._native.notes())

    def write(self, path: "str | os.PathLike[str]", force: bool = False, *, plots: bool = False) -> None:
        """Writes the run folder ``silentrun run --out PATH`` writes (same bytes, manifest last);
        with `plots`, also every figure into PATH/figures/, as ``--plots`` (same bytes).

        Refused when `path` exists and is not empty, unless `force` (then
        replaced whole once the new folder is complete).
        """
        self._native.write(os.fspath(path), force, plots)

    def figures(
        self,
        out_dir: "str | os.PathLike[str] | None" = None,
        *,
        kinds: Union[None, str, Sequence[str]] = None,
        times: Union[None, str, Sequence[Union[float, str]]] = None,
        vehicle: int = 0,
        formats: Union[str, Sequence[str]] = ("png", "svg"),
        width_px: int = 1200,
        force: bool = False,
    ) -> Figures:
        """The run's figures, drawn by the library as ``silentrun plot RUN`` draws them (the same
        functions and options, the same bytes), after the paper's Figs. 1–4.

        Args:
            out_dir: also write them into this folder (created if missing), e.g. ``out/run/figures``.
                Refused before anything is written when a file of the same name is there, unless
                `force` (those are overwritten; other files are left alone).
            kinds: currents, potential, energy, paths, surface, timeseries (a list or a
                comma-separated text; default all). ``compare`` is a compare's figure.
            times: times of the time-dependent figures: seconds, or texts such as ``"2.5h"``,
                ``"30min"`` (default: 0.1, 2.5 and 4 h for potential and energy, 4 h for
                currents and surface), snapped to the planner step and clipped to the run.
            vehicle: the vehicle whose potential U is drawn.
            formats: ``png`` and/or ``svg``.
            width_px: image width, 400 to 6000 px (text is sized for 1200).
            force: overwrite figures of the same names in `out_dir`.

        Returns:
            {file name: bytes}, e.g. ``paths.png``, ``energy_t2.50h.svg``, ``potential_v0_t0.10h.png``
            (show one with ``IPython.display.Image(data=...)``).

        Drawn with the GIL released. Raises SilentrunError for an unknown kind or format, a
        time that is not one, a vehicle the run lacks, or files in the way.
        """
        drawn = self._native.figures(
            _listed(kinds),
            _times_text(times),
            vehicle,
            _listed(formats),
            width_px,
            None if out_dir is None else os.fspath(out_dir),
            force,
        )
        return dict(drawn)

    def __repr__(self) -> str:
        f = self.fleet
        return (
            f"RunResult(strategy={self.metrics['strategy']!r}, vehicles={len(self.metrics['vehicles'])}, "
            f"arrivals={f['arrivals']}, detections={f['detections']}, exposure_mean_e_m={f['exposure_mean_e_m']:.1f})"
        )


def run(
    scenario: Scenario = None,
    strategy: Optional[str] = None,
    seed: Optional[int] = None,
    run_index: int = 0,
    vehicle: Optional[str] = None,
    out: "str | os.PathLike[str] | None" = None,
    *,
    paper_terms: bool = False,
    force: bool = False,
    plots: bool = False,
) -> RunResult:
    """Simulates one scenario with one strategy, as ``silentrun run``.

    Args:
        scenario: None (the built-in default), a dict, TOML text or a path.
        strategy: potential-field, minimum-energy, obstacle-avoidance or guided
            (default: the scenario's ``planner.strategy``).
        seed: seed of every random draw (default: the scenario's).
        run_index: index of the random streams; ``compare`` uses 0..runs-1.
        vehicle: vehicle model, ``kinematic`` or ``remus100`` (default: the scenario's).
        out: also write the run folder here (as ``--out``: refused before the simulation when it
            exists and is not empty, or another command is writing it).
        paper_terms: the potential field as the paper publishes it (``--paper-terms``).
        force: replace an existing, non-empty `out` whole.
        plots: also draw every figure into `out`/figures/ (``--plots``; see :meth:`RunResult.figures`).

    The simulation runs with the GIL released.

    Raises:
        SilentrunError: the scenario or an argument is refused (the library's message).
    """
    if plots and out is None:
        raise SilentrunError("plots=True draws into out/figures/: give out (or call .figures(out_dir))")
    target = None if out is None else os.fspath(out)
    return RunResult(
        _native.run(*source(scenario), strategy, seed, run_index, vehicle, paper_terms, target, force, plots)
    )


def load_run(path: "str | os.PathLike[str]") -> RunResult:
    """Reads a run folder written by ``silentrun run`` or :meth:`RunResult.write` (manifest checked)."""
    return RunResult(_native.load_run(os.fspath(path)))


def _flat_summary(s: Mapping[str, Any]) -> Dict[str, Any]:
    """One strategy's summary as one row: arrivals first, each statistic as _mean/_std/_min/_max."""
    row: Dict[str, Any] = {
        "arrival_rate": s["arrival_rate"],
        "arrived_vehicles": s["arrived_vehicles"],
        "vehicles": s["vehicles"],
        "low_arrivals": s["low_arrivals"],
    }
    stats = [
        "arrivals",
        "exposure_mean_e_m",
        "exposure_arrived_e_m",
        "power_paper_km2_per_s",
        "power_total_m2_per_s",
        "power_arrived_m2_per_s",
        "detections",
    ]
    for name in stats:
        stat = s.get(name)
        for part in ("mean", "std", "min", "max"):
            row[f"{name}_{part}"] = None if stat is None else stat[part]
    for name in (
        "detected_arrived_fraction",
        "collisions_total",
        "obstacle_entries_total",
        "boundary_exits_total",
        "local_minimum_escapes_total",
        "min_separation_m",
        "min_obstacle_clearance_m",
    ):
        row[name] = s.get(name)
    paper = s.get("paper_table_i")
    for key, name in (
        ("exposure_e_m", "paper_exposure_e_m"),
        ("power_km2_per_s", "paper_power_km2_per_s"),
        ("detections_per_run", "paper_detections"),
    ):
        row[name] = None if paper is None else paper[key]
    return row


class CompareResult:
    """A finished compare: compare.json and the tables built from it.

    ``report`` is compare.json as a dict (every run, every strategy, the
    summary); ``table`` (Table I: metric × strategy), ``summary``,
    ``per_vehicle`` and ``against_minimum_energy`` are DataFrames of it; ``optimal`` is optimal.json (with ``optimal=True``);
    ``markdown`` is compare.md.
    """

    def __init__(self, native: "_native.NativeCompare") -> None:
        self._native = native

    @cached_property
    def report(self) -> Dict[str, Any]:
        """compare.json as a dict: seed, runs, strategies, summary, paired, currents, per_run, belief."""
        return json.loads(self._native.report_json())

    @cached_property
    def summary(self) -> pd.DataFrame:
        """Strategy × metric: arrivals first, then exposure, power and detections (mean/std/min/max),
        safety totals and Table I's values (``paper_*``; NaN for guided)."""
        rows = {s["strategy"]: _flat_summary(s) for s in self.report["summary"]}
        df = pd.DataFrame.from_dict(rows, orient="index")
        df.index.name = "strategy"
        return df

    @cached_property
    def table(self) -> pd.DataFrame:
        """The Table I reproduction as compare.md prints it: metric × strategy, arrivals first
        (the mean over runs; the paper's Table I beside it in ``paper`` rows, NaN for guided)."""
        s = self.summary
        rows = [
            ("arrival rate", "arrival_rate"),
            ("exposure per vehicle, all (E·m)", "exposure_mean_e_m_mean"),
            ("paper: exposure per vehicle (E·m)", "paper_exposure_e_m"),
            ("exposure per arrived vehicle (E·m)", "exposure_arrived_e_m_mean"),
            ("power required, fleet (km²/s)", "power_paper_km2_per_s_mean"),
            ("paper: power required (km²/s)", "paper_power_km2_per_s"),
            ("power per arrived vehicle (m²/s)", "power_arrived_m2_per_s_mean"),
            ("sensor detections per run", "detections_mean"),
            ("paper: sensor detections", "paper_detections"),
            ("collisions (all runs)", "collisions_total"),
            ("obstacle entries (all runs)", "obstacle_entries_total"),
            ("exits from S (all runs)", "boundary_exits_total"),
            ("local-minimum escapes (all runs)", "local_minimum_escapes_total"),
        ]
        t = pd.DataFrame({label: s[col] for label, col in rows if col in s.columns}).T
        t.index.name = "metric"
        return t

    @cached_property
    def per_vehicle(self) -> pd.DataFrame:
        """One row per (run, strategy, vehicle): arrived, exposure_e_m, power_m2_per_s, detected, …"""
        rows = []
        for r in self.report["per_run"]:
            for outcome in r["outcomes"]:
                for v in _vehicle_rows(outcome["vehicles"]):
                    rows.append({"run": r["run"], "strategy": outcome["strategy"], **v})
        return pd.DataFrame(rows)

    @cached_property
    def against_minimum_energy(self) -> pd.DataFrame:
        """The paired ratios against minimum energy over the vehicles both brought to their goal:
        exposure_ratio, detection_ratio, power_ratio, and the detections per run of both."""
        rows = []
        for p in self.report["paired"]:
            mine, base = p["detections_per_run"]
            rows.append(
                {
                    "strategy": p["strategy"],
                    "baseline": p["baseline"],
                    "vehicles": p["vehicles"],
                    "exposure_ratio": p["exposure_ratio"],
                    "detection_ratio": p["detection_ratio"],
                    "power_ratio": p["power_ratio"],
                    "detections_per_run": mine,
                    "baseline_detections_per_run": base,
                }
            )
        cols = [
            "strategy",
            "baseline",
            "vehicles",
            "exposure_ratio",
            "detection_ratio",
            "power_ratio",
            "detections_per_run",
            "baseline_detections_per_run",
        ]
        return pd.DataFrame(rows, columns=cols).set_index("strategy")

    @cached_property
    def optimal(self) -> Optional[Dict[str, Any]]:
        """optimal.json (each run's optimum and every strategy's gap) with ``optimal=True``, else None."""
        text = self._native.optimal_json()
        return None if text is None else json.loads(text)

    @property
    def markdown(self) -> str:
        """compare.md: the Table I comparison as Markdown."""
        return self._native.markdown()

    @property
    def run_scenarios_toml(self) -> List[str]:
        """Each run's explicit scenario as TOML (scenarios/run-NNN.resolved.toml)."""
        return list(self._native.run_scenarios_toml())

    def write(self, path: "str | os.PathLike[str]", force: bool = False, *, plots: bool = False) -> None:
        """Writes the compare folder ``silentrun compare --out PATH`` writes (no replays).

        With `plots`, as ``--plots``: also the comparison figure into PATH/figures/ and run 0 of
        every strategy (simulated again, with its trajectories) as the run folder
        PATH/runs/STRATEGY/ with all its figures. Refused when `path` exists and is not empty,
        unless `force` (then replaced whole once the new folder is complete).
        """
        self._native.write(os.fspath(path), force, plots)

    def figures(
        self,
        out_dir: "str | os.PathLike[str] | None" = None,
        *,
        formats: Union[str, Sequence[str]] = ("png", "svg"),
        width_px: int = 1200,
        force: bool = False,
    ) -> Figures:
        """The comparison figure (Table I: each strategy's mean ± std beside the paper's values),
        drawn by the library as ``silentrun plot COMPARE`` draws it (the same bytes).

        Args:
            out_dir: also write it into this folder (created if missing); refused when a file of
                the same name is there, unless `force`.
            formats: ``png`` and/or ``svg``.
            width_px: image width, 400 to 6000 px.

        Returns:
            {file name: bytes}: ``compare.png``, ``compare.svg``.
        """
        drawn = self._native.figures(
            _listed(formats), width_px, None if out_dir is None else os.fspath(out_dir), force
        )
        return dict(drawn)

    def __repr__(self) -> str:
        r = self.report
        return f"CompareResult(runs={r['runs']}, seed={r['seed']}, strategies={r['strategies']})"


def compare(
    scenario: Scenario = None,
    runs: int = 5,
    seed: Optional[int] = None,
    strategies: Union[None, str, Sequence[str]] = None,
    vehicle: Optional[str] = None,
    *,
    optimal: bool = False,
    paper_terms: bool = False,
    jobs: Optional[int] = None,
    out: "str | os.PathLike[str] | None" = None,
    force: bool = False,
    plots: bool = False,
) -> CompareResult:
    """The Table I experiment, as ``silentrun compare``: `runs` random draws × every strategy.

    The numbers are those of ``silentrun compare`` with the same arguments
    (compare.json equal, byte for byte); they do not depend on `jobs`.

    Args:
        scenario: None (the built-in default), a dict, TOML text or a path.
        runs: random scenarios R (the paper: 5).
        seed: seed of every random draw (default: the scenario's).
        strategies: names, in report order (default: all, Table I's three then guided).
        vehicle: vehicle model, ``kinematic`` or ``remus100`` (default: the scenario's).
        optimal: also each vehicle's optimal path and every strategy's gap (``--optimal``).
        paper_terms: the potential field as the paper publishes it (``--paper-terms``).
        jobs: worker threads (default: all cores).
        out: also write the compare folder here (refused before the simulations when it exists
            and is not empty); `force` replaces an existing one whole.
        plots: with `out`, as ``--plots``: the comparison figure into `out`/figures/ and run 0 of
            every strategy as `out`/runs/STRATEGY/ with all its figures (see :meth:`CompareResult.write`).

    The simulations run with the GIL released.
    """
    if runs < 1:
        raise SilentrunError(f"runs must be at least 1, got {runs}")
    if plots and out is None:
        raise SilentrunError("plots=True draws into out/: give out (or call .figures(out_dir) on the result)")
    target = None if out is None else os.fspath(out)
    native = _native.compare(
        *source(scenario), runs, seed, names(strategies), vehicle, paper_terms, optimal, jobs, target, force, plots
    )
    return CompareResult(native)


def _axis_texts(axes: Union[Mapping[str, Any], Sequence[str], str]) -> List[str]:
    """``--set`` texts from {path: [values]} / {path: "log:LO:HI:N"} or a list of texts."""
    if isinstance(axes, str):
        return [axes]
    if isinstance(axes, Mapping):
        out = []
        for path, values in axes.items():
            if isinstance(values, str):
                out.append(f"{path}={values}")
            else:
                out.append(f"{path}=" + ",".join(repr(float(v)) for v in values))
        return out
    return [str(a) for a in axes]


class SweepResult:
    """A finished sweep: sweep.json (``report``) and sweep.csv (``table``)."""

    def __init__(self, files: "List[Tuple[str, str]]") -> None:
        self._files = dict(files)
        self._json, self._csv = self._files["sweep.json"], self._files["sweep.csv"]

    @cached_property
    def report(self) -> Dict[str, Any]:
        """sweep.json: seed, runs, strategies, axes and every point's summary, ratios and Pareto flag."""
        return json.loads(self._json)

    @cached_property
    def table(self) -> pd.DataFrame:
        """sweep.csv: point, strategy, arrival_rate, exposure/power per arrived vehicle, detections,
        the three ratios against minimum energy, pareto."""
        return frame(self._csv)

    def write(self, path: "str | os.PathLike[str]", force: bool = False) -> None:
        """Writes sweep.json, sweep.csv and scenario.toml into the folder `path` (the figures
        are not drawn)."""
        write_text_folder(path, self._files, force)


def sweep(
    axes: Union[Mapping[str, Any], Sequence[str], str],
    scenario: Scenario = None,
    runs: int = 10,
    seed: Optional[int] = None,
    strategies: Union[None, str, Sequence[str]] = None,
    vehicle: Optional[str] = None,
    *,
    paper_terms: bool = False,
    jobs: Optional[int] = None,
) -> SweepResult:
    """A weight sweep, as ``silentrun sweep``: a paired compare at every point of a grid.

    Args:
        axes: {dotted path: values} (e.g. ``{"planner.w_exposure": [300, 1000]}``, or a
            ``"log:LO:HI:N"`` / ``"lin:LO:HI:N"`` string as value), or ``--set`` texts.
        scenario, runs, seed, vehicle, paper_terms, jobs: as :func:`compare`.
        strategies: default potential-field and minimum-energy; the first one's Pareto front is flagged.
    """
    return SweepResult(
        _native.sweep(*source(scenario), _axis_texts(axes), runs, seed, names(strategies), vehicle, paper_terms, jobs)
    )
