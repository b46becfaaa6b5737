"""Shared fixtures of the Python tests: the CLI and the source tree (set by ctest)."""
import os
import pathlib

import pytest

HERE = pathlib.Path(__file__).resolve().parent
SOURCE = pathlib.Path(os.environ.get("VMR_SOURCE_DIR", HERE.parent.parent))
BINARY = pathlib.Path(os.environ.get("VMR_BINARY_DIR", SOURCE / "build"))


@pytest.fixture(scope="session")
def cli():
    """Path of the vmrheo program of this build (tests comparing with it skip without it)."""
    p = pathlib.Path(os.environ.get("VMR_CLI", BINARY / "vmrheo"))
    if not p.exists():
        pytest.skip("no vmrheo program at %s" % p)
    return str(p)


@pytest.fixture(scope="session")
def source_dir():
    return SOURCE
