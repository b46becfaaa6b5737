"""No memory lost by the extension under valgrind (memcheck, definite leaks).

Python itself and NumPy lose a few blocks at start-up (module init): only
the leaks whose stack passes through vmrheo._core or the library (vmr_*)
count. About 20 s; skipped without valgrind or under a sanitizer build.
"""
import os
import pathlib
import re
import shutil
import subprocess
import sys

import pytest


@pytest.mark.skipif(shutil.which("valgrind") is None, reason="no valgrind")
@pytest.mark.skipif(bool(os.environ.get("VMR_SANITIZE_BUILD")), reason="sanitizer build")
def test_no_definite_leak_or_invalid_access(tmp_path):
    script = pathlib.Path(__file__).with_name("valgrind_cycle.py")
    env = dict(os.environ, PYTHONMALLOC="malloc")
    log = tmp_path / "vg.log"
    r = subprocess.run(["valgrind", "--leak-check=full", "--show-leak-kinds=definite", "--num-callers=40",
                        "--log-file=%s" % log, sys.executable, str(script)], env=env, capture_output=True,
                       text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    text = log.read_text()
    blocks = re.split(r"\n==\d+== \n", text)
    ours = [b for b in blocks if "definitely lost in loss record" in b and ("_core" in b or "vmr_" in b)]
    assert not ours, "\n----\n".join(ours)[:4000]
    bad = [b for b in blocks if re.search(r"Invalid (read|write)|uninitialised|Invalid free", b)
           and ("_core" in b or "vmr_" in b)]
    assert not bad, "\n----\n".join(bad)[:4000]
