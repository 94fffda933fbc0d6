"""The example notebooks (examples/*.ipynb): stored clean, valid, through the Python API only.
They are executed headless by `python/run_notebook.py` (python/ci.sh runs it after these tests)."""

import json

import pytest

from conftest import REPO

NOTEBOOKS = sorted((REPO / "examples").glob("*.ipynb"))


def test_there_is_the_table_one_notebook():
    assert REPO / "examples" / "table_one.ipynb" in NOTEBOOKS


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.name for p in NOTEBOOKS])
def test_notebooks_are_stored_clean_and_use_the_python_api(path):
    nb = json.loads(path.read_text(encoding="utf-8"))
    assert nb["nbformat"] == 4 and nb["metadata"]["kernelspec"]["name"] == "python3"
    code = [c for c in nb["cells"] if c["cell_type"] == "code"]
    assert code and any(c["cell_type"] == "markdown" for c in nb["cells"])
    for i, cell in enumerate(code):
        assert cell["outputs"] == [] and cell["execution_count"] is None, f"code cell {i} is stored with outputs"
        source = "".join(cell["source"])
        # No command line, no shell: everything through `import silentrun`.
        assert "subprocess" not in source and not any(line.lstrip().startswith("!") for line in source.splitlines())
    assert any("import silentrun as sr" in "".join(c["source"]) for c in code)
