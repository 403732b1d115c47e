"""docs/python.md's examples run as written, in order, in a folder holding the samples."""
import os
import pathlib
import re

import pytest

from conftest import run_cli

DOC = pathlib.Path(__file__).resolve().parents[2] / "docs" / "python.md"


def test_the_walk_through_runs(tmp_path, monkeypatch):
    pytest.importorskip("matplotlib", reason="python3-matplotlib is not installed (scripts/setup.sh installs it)")
    blocks = re.findall(r"```python\n(.*?)```", DOC.read_text(), re.S)
    assert len(blocks) >= 8
    run_cli("sample", tmp_path / "samples")
    monkeypatch.chdir(tmp_path)
    scope = {}
    for k, code in enumerate(blocks):
        exec(compile(code, f"{DOC.name} block {k + 1}", "exec"), scope)
    for made in ("walk.png", "matrix.png", "path.png", "frame.png", "pair.png", "walk_15fps.bvh", "moves.sqlite"):
        assert (tmp_path / made).stat().st_size > 0, made
