"""Shared fixtures: the test scenarios and the ``silentrun`` command line to compare against."""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
REPO = HERE.parent.parent
#: The library's small explicit scenario (2 vehicles, 3 sensors, 1 obstacle, 1 h, uniform current).
SMALL = REPO / "crates" / "silentrun" / "tests" / "fixtures" / "small.toml"
#: A small random scenario placed on the Earth (runs differ; run.geojson is written).
RANDOM = HERE / "fixtures" / "random.toml"


def _find_cli() -> Path | None:
    env = os.environ.get("SILENTRUN_BIN")
    if env:
        return Path(env)
    for p in (REPO / "target" / "release" / "silentrun", REPO / "python" / "target" / "release" / "silentrun"):
        if p.is_file():
            return p
    return None


@pytest.fixture(scope="session")
def cli() -> Path:
    """The ``silentrun`` binary: $SILENTRUN_BIN, an existing release build, or one built now
    (``cargo build --release -p silentrun-cli`` into python/target, sharing the package's
    dependencies). Skips the test when there is no binary and no cargo."""
    found = _find_cli()
    if found is not None:
        return found
    cargo = shutil.which("cargo")
    if cargo is None:
        pytest.skip("no silentrun binary (set SILENTRUN_BIN) and no cargo to build one")
    env = dict(os.environ, CARGO_TARGET_DIR=str(REPO / "python" / "target"))
    subprocess.run([cargo, "build", "--release", "--quiet", "-p", "silentrun-cli"], cwd=REPO, env=env, check=True)
    return REPO / "python" / "target" / "release" / "silentrun"


def run_cli(cli: Path, *args: str) -> subprocess.CompletedProcess:
    """Runs the command line quietly; fails the test with its stderr when it fails."""
    # The CLI's currents cache goes where the Rust tests keep theirs, never into the user's home.
    env = dict(os.environ, SILENTRUN_CACHE_DIR=str(REPO / "target" / "tmp" / "silentrun-cache"))
    p = subprocess.run([str(cli), "--quiet", *args], capture_output=True, text=True, env=env)
    assert p.returncode == 0, f"silentrun {' '.join(args)} failed:\n{p.stderr}"
    return p


def folder_bytes(d: Path) -> dict:
    """Every file under `d` (relative path -> bytes)."""
    return {str(p.relative_to(d)): p.read_bytes() for p in sorted(d.rglob("*")) if p.is_file()}
