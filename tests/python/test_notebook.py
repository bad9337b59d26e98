"""examples/explore.ipynb executes headless (jupyter nbconvert --execute) and draws every plot."""
import json
import os
import subprocess
import sys

import pytest

from conftest import SOURCE_DIR


def test_notebook_executes(tmp_path):
    pytest.importorskip("nbconvert")
    pytest.importorskip("ipykernel")
    nb = os.path.join(SOURCE_DIR, "examples", "explore.ipynb")
    # A generous deadline that only turns a hang into a failure (the notebook takes about a minute).
    subprocess.run([sys.executable, "-m", "nbconvert", "--to", "notebook", "--execute",
                    "--ExecutePreprocessor.timeout=600", "--output-dir", str(tmp_path), "--output", "out.ipynb",
                    nb], check=True, capture_output=True, env=dict(os.environ, MPLBACKEND="Agg"))
    out = json.loads((tmp_path / "out.ipynb").read_text())
    code = [c for c in out["cells"] if c["cell_type"] == "code"]
    errors = [o for c in code for o in c.get("outputs", []) if o.get("output_type") == "error"]
    assert not errors
    pngs = [c for c in code if any("image/png" in o.get("data", {}) for o in c.get("outputs", []))]
    assert len(pngs) == 3  # the PDFs, the comparison, the map
