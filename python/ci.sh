#!/usr/bin/env bash
# The Python package's check: a fresh virtual environment, `pip install ./python` (builds the
# native module with maturin, release mode, into python/target) with pandas, xarray,
# dask.distributed and what the example notebook needs (matplotlib, and nbclient with an
# ipykernel to execute it headless), then pytest on python/tests, then every examples/*.ipynb
# executed by python/run_notebook.py (fails on any cell error).
# The tests compare with the `silentrun` command line: $SILENTRUN_BIN, target/release/silentrun,
# or one the tests build into python/target (sharing the package's compiled dependencies).
# Usage: python/ci.sh [VENV_DIR]     (default: python/target/ci-venv; extra pytest arguments in $PYTEST_ARGS)
set -euo pipefail
repo="$(cd "$(dirname "$0")/.." && pwd)"
venv="${1:-$repo/python/target/ci-venv}"
cd "$repo"
start=$(date +%s)
python3 -m venv --clear "$venv"
"$venv/bin/pip" install --quiet --upgrade pip
"$venv/bin/pip" install ./python pytest pandas numpy xarray "dask[distributed]" matplotlib nbclient nbformat ipykernel
built=$(date +%s)
echo "ci.sh: installed in $((built - start)) s"
# shellcheck disable=SC2086
"$venv/bin/python" -m pytest python/tests -q ${PYTEST_ARGS:-}
tested=$(date +%s)
echo "ci.sh: tests took $((tested - built)) s"
"$venv/bin/python" python/run_notebook.py
echo "ci.sh: notebook took $(($(date +%s) - tested)) s, $(($(date +%s) - start)) s in all"
