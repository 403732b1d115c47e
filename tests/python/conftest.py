"""Fixtures for the Python module's tests (run by ctest as Python.*, with PYTHONPATH at the build
tree's python/ and SEGUE_CLI naming the segue program the results are compared with)."""
import os
import pathlib
import shutil
import subprocess

import pytest

import segue

HERE = pathlib.Path(__file__).resolve().parent
SHARED = pathlib.Path(os.environ.get("SEGUE_SHARED_DATA", HERE.parent.parent.parent / "shared" / "data"))


def cli_path():
    p = os.environ.get("SEGUE_CLI") or shutil.which("segue")
    if not p:
        pytest.skip("SEGUE_CLI not set and no segue on PATH")
    return p


def run_cli(*args, check=True):
    """Runs the segue program; returns its stdout. A failure shows its stderr."""
    r = subprocess.run([cli_path(), *map(str, args)], capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError(f"segue {' '.join(map(str, args))} exited {r.returncode}: {r.stderr}")
    return r


@pytest.fixture(scope="session")
def samples(tmp_path_factory):
    """The built-in sample motions (segue sample), written once per session."""
    d = tmp_path_factory.mktemp("samples")
    run_cli("sample", d)
    return d


@pytest.fixture(scope="session")
def sample_db(samples, tmp_path_factory):
    """A database of the samples built by the Python API."""
    return segue.build(str(tmp_path_factory.mktemp("db") / "samples.sqlite"), [str(samples)])


def shared(*parts):
    p = SHARED.joinpath(*parts)
    if not p.exists():
        pytest.skip(f"shared data not here: {p}")
    return p
