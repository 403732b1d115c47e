"""`cmake --install` puts a package that imports on its own (no build tree on the path)."""
import os
import pathlib
import subprocess
import sys

import pytest


def test_the_installed_package_imports(tmp_path, samples):
    build = os.environ.get("SEGUE_BUILD_DIR")
    if not build:
        pytest.skip("SEGUE_BUILD_DIR not set (ctest sets it)")
    prefix = tmp_path / "prefix"
    subprocess.run(["cmake", "--install", build, "--prefix", str(prefix)], check=True, capture_output=True)
    site = prefix / "lib" / f"python{sys.version_info.major}.{sys.version_info.minor}" / "dist-packages"
    assert (site / "segue" / "__init__.py").exists() and (site / "segue" / "_segue.pyi").exists()
    assert (prefix / "share" / "segue" / "segue_motion.zip").exists()
    code = ("import segue, sys; c = segue.load(sys.argv[1]); img = segue.render(c, 5, width=64, height=32);"
            "print(segue.__file__, c.rotations.shape, img.shape)")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(site)
    r = subprocess.run([sys.executable, "-c", code, str(samples / "walk.bvh")], capture_output=True, text=True, env=env, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert str(site) in r.stdout and "(240, 21, 4)" in r.stdout and "(32, 64, 3)" in r.stdout
