#!/usr/bin/env python3
"""The Python module's costs over the C++ it calls (issue 16's benchmark).

  PYTHONPATH=build/ci/python python3 benchmarks/bench_python.py [SEGUE_PROGRAM]

1. One steering step from Python against the C++ step measured in the same run (the binding times
   each Steering::step itself): the overhead is the rest of the Python call. Target: under 5 us.
2. A clip into NumPy: load() then the rotations/translations/root_positions arrays, for a short and
   a 100x longer file. The arrays are views, so taking them costs the same at any length; load()
   grows with the file only (it is the C++ reader's time).
"""
import os
import pathlib
import statistics
import subprocess
import sys
import tempfile
import time

import segue


def best_of(n, f):
    times = []
    for _ in range(n):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return min(times), statistics.median(times)


def main():
    cli = sys.argv[1] if len(sys.argv) > 1 else os.environ.get("SEGUE_CLI", "build/ci/segue")
    with tempfile.TemporaryDirectory() as d:
        d = pathlib.Path(d)
        subprocess.run([cli, "sample", str(d / "s")], check=True, capture_output=True)
        db = segue.build(str(d / "db.sqlite"), [str(d / "s")])

        # 1. Steering steps.
        print("steering step (20,000 steps per run, best of 5 runs):")
        for record in (False, True):
            results = []
            for _ in range(5):
                s = segue.Steering(db, record=record)
                n = 20000
                t0 = time.perf_counter()
                for k in range(n):
                    s.step(0.001 * k, 1.3)
                total = (time.perf_counter() - t0) / n
                cpp = s.step_seconds / s.steps
                results.append((total - cpp, total, cpp))
            over, total, cpp = min(results)
            print(f"  record={record!s:5}: {total * 1e6:6.2f} us per step from Python, C++ step {cpp * 1e6:6.2f} us, "
                  f"Python overhead {over * 1e6:5.2f} us (target < 5 us: {'met' if over < 5e-6 else 'NOT met'})")

        # 2. Loading into NumPy.
        short, _ = segue.synth(db, seconds=8, seed=1)
        long_, _ = segue.synth(db, seconds=800, seed=1)
        paths = {}
        for name, c in (("short", short), ("long", long_)):
            paths[name] = str(d / f"{name}.bvh")
            segue.save(c, paths[name])
        print("a clip into NumPy (best of 7):")
        rows = []
        for name in ("short", "long"):
            p = paths[name]
            clip = segue.load(p)
            load_t, _ = best_of(7, lambda: segue.load(p))
            view_t, _ = best_of(7, lambda: (clip.rotations, clip.translations, clip.root_positions))
            copy_t, _ = best_of(7, lambda: (clip.rotations.copy(), clip.translations.copy()))
            rows.append((name, len(clip), os.path.getsize(p), load_t, view_t, copy_t))
            print(f"  {name:5}: {len(clip):6d} frames, {os.path.getsize(p) / 1e6:6.2f} MB: load {load_t * 1e3:8.2f} ms "
                  f"({load_t / os.path.getsize(p) * 1e9:5.2f} ns/byte); three arrays {view_t * 1e6:6.2f} us (views); a copy of them would be {copy_t * 1e3:6.2f} ms")
        (_, f0, b0, l0, v0, _), (_, f1, b1, l1, v1, _) = rows
        print(f"  {f1 / f0:.0f}x the frames: views {v1 / v0:.2f}x the time (no copy), load {l1 / l0:.1f}x for {b1 / b0:.1f}x the bytes")


if __name__ == "__main__":
    main()
