"""Pictures as NumPy arrays and files; the module inside headless Blender."""
import os
import pathlib
import shutil
import subprocess

import numpy as np
import pytest

import segue


def test_render_to_an_array_and_files(samples, tmp_path):
    c = segue.load(str(samples / "walk.bvh"))
    img = segue.render(c, 30, width=320, height=180)
    assert img.shape == (180, 320, 3) and img.dtype == np.uint8
    assert img.std() > 10  # a figure on the ground, not a blank picture
    other = segue.render(c, 90, width=320, height=180)
    assert np.abs(other.astype(int) - img).max() > 50
    lines = segue.render([c, c.mirror()], 30, width=320, height=180, mode="lines")
    assert lines.shape == img.shape
    assert segue.render_file(c, str(tmp_path / "f.png"), frames=10) == 1
    png = (tmp_path / "f.png").read_bytes()
    assert png.startswith(b"\x89PNG")
    assert segue.png_bytes(img).startswith(b"\x89PNG") and c._repr_png_().startswith(b"\x89PNG")
    if shutil.which("ffmpeg"):
        assert segue.render_file(c, str(tmp_path / "f.mp4"), frames=(0, 30), width=320, height=180) == 30
        assert (tmp_path / "f.mp4").stat().st_size > 1000
        assert "<video" in segue.Video(c.slice(0, 20), width=160, height=90)._repr_html_()
    with pytest.raises(segue.Error):
        segue.render(c, 10**6)
    with pytest.raises(segue.Error):
        segue.render_file(c, str(tmp_path / "f.tiff"))


def test_the_module_imports_inside_headless_blender(samples, tmp_path):
    blender = shutil.which("blender")
    if not blender:
        pytest.skip("blender not installed")
    here = pathlib.Path(segue.__file__).resolve().parent.parent
    script = tmp_path / "in_blender.py"
    script.write_text(
        "import sys\n"
        f"sys.path.insert(0, {str(here)!r})\n"
        "import bpy, segue\n"
        f"c = segue.load({str(samples / 'walk.bvh')!r})\n"
        "assert c.rotations.shape[2] == 4\n"
        "print('SEGUE_IN_BLENDER', bpy.app.version_string, len(c), c.positions().shape)\n"
    )
    r = subprocess.run([blender, "-b", "--factory-startup", "--python-exit-code", "1", "--python", str(script)], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "SEGUE_IN_BLENDER 3." in r.stdout
