"""Executes the example notebooks headless (nbclient, an ipykernel in this Python) and fails on
the first cell that raises; checks first that each is stored clean (no outputs, no execution
counts). Usage: python python/run_notebook.py [NOTEBOOK ...] [--save DIR]
(default: examples/*.ipynb; --save writes the executed copies into DIR, the stored ones stay clean).
Each runs in a temporary working folder; matplotlib draws through ipykernel's inline backend
(no display needed)."""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import nbformat
from nbclient import NotebookClient
from nbclient.exceptions import CellExecutionError

REPO = Path(__file__).resolve().parent.parent


def dirty_cells(nb: nbformat.NotebookNode) -> list:
    """Indices of code cells stored with outputs or an execution count."""
    return [
        i
        for i, cell in enumerate(nb.cells)
        if cell.cell_type == "code" and (cell.get("outputs") or cell.get("execution_count") is not None)
    ]


def execute(path: Path, save: Path | None, timeout_s: int) -> float:
    nb = nbformat.read(path, as_version=4)
    nbformat.validate(nb)
    dirty = dirty_cells(nb)
    if dirty:
        raise SystemExit(f"{path}: cells {dirty} are stored with outputs; clear them (store the notebook clean)")
    started = time.perf_counter()
    with tempfile.TemporaryDirectory() as cwd:
        client = NotebookClient(
            nb, timeout=timeout_s, kernel_name="python3", resources={"metadata": {"path": cwd}}
        )
        try:
            client.execute()
        except CellExecutionError as e:
            raise SystemExit(f"{path}: a cell failed:\n{e}") from None
    took = time.perf_counter() - started
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs if o.output_type == "error"]
    if errors:
        raise SystemExit(f"{path}: {len(errors)} cell(s) gave an error: {errors[0].get('ename')}")
    images = sum(
        1 for c in nb.cells if c.cell_type == "code" for o in c.outputs if "image/png" in o.get("data", {})
    )
    if save is not None:
        save.mkdir(parents=True, exist_ok=True)
        nbformat.write(nb, save / path.name)
    print(f"run_notebook: {path.relative_to(REPO) if path.is_relative_to(REPO) else path}: "
          f"{len(nb.cells)} cells, {images} images, executed in {took:.1f} s")
    return took


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("notebooks", nargs="*", type=Path)
    ap.add_argument("--save", type=Path, help="write the executed notebooks into this folder")
    ap.add_argument("--timeout", type=int, default=600, help="seconds per cell (default 600)")
    a = ap.parse_args()
    notebooks = [p.resolve() for p in a.notebooks] or sorted((REPO / "examples").glob("*.ipynb"))
    if not notebooks:
        raise SystemExit("run_notebook: no notebook found in examples/")
    for p in notebooks:
        execute(p, a.save, a.timeout)


if __name__ == "__main__":
    sys.exit(main())
