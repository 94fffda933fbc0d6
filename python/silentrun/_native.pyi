"""Type stubs of the native module ``silentrun._native`` (built from python/src by PyO3).

Scenarios are passed as ``(kind, value)``: kind ``default`` (value ignored), ``path`` (a TOML
file), ``toml`` (TOML text) or ``json`` (a dict as JSON). Buffers are flat native-endian float64
``bytes`` (``numpy.ndarray.tobytes()`` / ``numpy.frombuffer``).
"""

from typing import List, Optional, Sequence, Tuple

class SilentrunError(ValueError):
    """A scenario, data file, argument or output folder that silentrun refuses; the message
    names the file, the field and the fix."""

def default_scenario_json() -> str: ...
def default_scenario_toml() -> str: ...
def scenario_json(kind: str, value: str) -> str: ...
def scenario_toml(kind: str, value: str) -> str: ...
def strategy_names() -> List[str]: ...
def version() -> str: ...

class NativeRun:
    """A simulated run: what ``silentrun run`` writes, in memory."""

    def trajectories_csv(self) -> str: ...
    def sensors_csv(self) -> str: ...
    def obstacles_csv(self) -> str: ...
    def metrics_json(self) -> str: ...
    def currents_json(self) -> str: ...
    def geojson(self) -> Optional[str]: ...
    def scenario_toml(self) -> str: ...
    def notes(self) -> List[str]: ...
    def write(self, path: str, force: bool = False, plots: bool = False) -> None: ...
    def figures(
        self,
        kinds: Optional[str] = None,
        times: Optional[str] = None,
        vehicle: int = 0,
        formats: Optional[str] = None,
        width_px: int = 1200,
        out: Optional[str] = None,
        force: bool = False,
    ) -> List[Tuple[str, bytes]]: ...

def run(
    kind: str,
    value: str,
    strategy: Optional[str] = None,
    seed: Optional[int] = None,
    run_index: int = 0,
    vehicle: Optional[str] = None,
    paper_terms: bool = False,
    out: Optional[str] = None,
    force: bool = False,
    plots: bool = False,
) -> NativeRun: ...
def load_run(path: str) -> NativeRun: ...

class NativeCompare:
    """A finished compare: what ``silentrun compare`` writes, in memory."""

    def report_json(self) -> str: ...
    def optimal_json(self) -> Optional[str]: ...
    def markdown(self) -> str: ...
    def run_scenarios_toml(self) -> List[str]: ...
    def write(self, path: str, force: bool = False, plots: bool = False) -> None: ...
    def figures(
        self,
        formats: Optional[str] = None,
        width_px: int = 1200,
        out: Optional[str] = None,
        force: bool = False,
    ) -> List[Tuple[str, bytes]]: ...

def compare(
    kind: str,
    value: str,
    runs: int = 5,
    seed: Optional[int] = None,
    strategies: Sequence[str] = ...,
    vehicle: Optional[str] = None,
    paper_terms: bool = False,
    optimal: bool = False,
    jobs: Optional[int] = None,
    out: Optional[str] = None,
    force: bool = False,
    plots: bool = False,
) -> NativeCompare: ...
def sweep(
    kind: str,
    value: str,
    axes: Sequence[str],
    runs: int = 10,
    seed: Optional[int] = None,
    strategies: Sequence[str] = ...,
    vehicle: Optional[str] = None,
    paper_terms: bool = False,
    jobs: Optional[int] = None,
) -> List[Tuple[str, str]]: ...
def optimal(
    kind: str,
    value: str,
    seed: Optional[int] = None,
    run_index: int = 0,
    vehicle: Optional[int] = None,
    resolution_m: float = 500.0,
    refine: int = 5,
) -> List[Tuple[str, str]]: ...
def breach(
    kind: str,
    value: str,
    side_from: str = "west",
    side_to: str = "east",
    at: Optional[float] = None,
    seed: Optional[int] = None,
    resolution_m: float = 250.0,
) -> List[Tuple[str, str]]: ...
def fit_currents(
    files: Sequence[str],
    hidden: Optional[int] = 10,
    hidden_candidates: Sequence[int] = ...,
    tidal: bool = False,
    holdout_every: Optional[int] = None,
    holdout_cells_every: Optional[int] = None,
    seed: int = 1,
    region: Optional[Sequence[float]] = None,
    origin: Optional[Sequence[float]] = None,
    epochs: int = 1000,
    qc: str = "primary",
    error_space: str = "original",
    record_epochs: bool = False,
) -> str: ...
def load_model(path: str) -> str: ...
def sample_network(model_json: str, a: bytes, b: bytes, t: bytes, geographic: bool) -> Tuple[bytes, bytes]: ...
def sample_grid(path: str, lon: bytes, lat: bytes, t: bytes, qc: str = "primary") -> Tuple[bytes, bytes]: ...
def field(
    kind: str,
    value: str,
    times: Sequence[float],
    resolution_m: float = 1000.0,
    seed: Optional[int] = None,
    run_index: int = 0,
    vehicle: Optional[int] = 0,
) -> Tuple[List[float], List[float], bytes, Optional[bytes], bytes, bytes, List[str]]: ...
def compare_shard_work(
    kind: str,
    value: str,
    number: int,
    count: int,
    runs: int = 5,
    seed: Optional[int] = None,
    strategies: Sequence[str] = ...,
    vehicle: Optional[str] = None,
    paper_terms: bool = False,
    optimal: bool = False,
) -> List[Tuple[str, str]]: ...
def compare_from_work(
    kind: str,
    value: str,
    work: Sequence[Tuple[str, str]],
    runs: int = 5,
    seed: Optional[int] = None,
    strategies: Sequence[str] = ...,
    vehicle: Optional[str] = None,
    paper_terms: bool = False,
    optimal: bool = False,
) -> NativeCompare: ...
def sweep_point_count(
    kind: str,
    value: str,
    axes: Sequence[str],
    seed: Optional[int] = None,
    strategies: Sequence[str] = ...,
    vehicle: Optional[str] = None,
    paper_terms: bool = False,
) -> int: ...
def sweep_point(
    kind: str,
    value: str,
    axes: Sequence[str],
    index: int,
    runs: int = 10,
    seed: Optional[int] = None,
    strategies: Sequence[str] = ...,
    vehicle: Optional[str] = None,
    paper_terms: bool = False,
) -> str: ...
def sweep_from_points(
    kind: str,
    value: str,
    axes: Sequence[str],
    reports: Sequence[str],
    runs: int = 10,
    seed: Optional[int] = None,
    strategies: Sequence[str] = ...,
    vehicle: Optional[str] = None,
    paper_terms: bool = False,
) -> List[Tuple[str, str]]: ...
