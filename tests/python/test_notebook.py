"""examples/python/tutorial.ipynb executes without an error (nbconvert from Debian's packages)."""
import os
import subprocess
import sys

import pytest


def test_tutorial_notebook(source_dir, cli, tmp_path):
    pytest.importorskip("vmrheo._core")
    nbformat = pytest.importorskip("nbformat")
    pytest.importorskip("nbconvert")
    pytest.importorskip("ipykernel")
    nb = source_dir / "examples" / "python" / "tutorial.ipynb"
    env = dict(os.environ, VMR_CLI=cli, PYDEVD_DISABLE_FILE_VALIDATION="1")
    env.pop("MPLBACKEND", None)          # the kernel's inline backend, which keeps the figures
    r = subprocess.run([sys.executable, "-m", "nbconvert", "--to", "notebook", "--execute",
                        "--ExecutePreprocessor.timeout=300", str(nb), "--output-dir", str(tmp_path),
                        "--output", "executed.ipynb"], env=env, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-3000:]
    done = nbformat.read(str(tmp_path / "executed.ipynb"), as_version=4)
    code = [c for c in done.cells if c.cell_type == "code"]
    assert all(c.execution_count for c in code)                # every cell ran
    outs = [o for c in code for o in c.outputs]
    assert not [o for o in outs if o.output_type == "error"]
    images = [o for o in outs if o.output_type == "display_data" and "image/png" in o.get("data", {})]
    assert len(images) >= 4                                    # snapshots, flow curve, CLI outputs, model
    text = "".join(o.get("text", "") for o in outs if o.output_type == "stream")
    assert "prepared: converged True" in text
    assert "frames;" in text                                   # the program's outputs were read back
