"""Motion databases from Python give exactly what the CLI gives."""
import json
import sqlite3
import threading
import time

import numpy as np
import pytest

import segue
from conftest import run_cli, shared


def tables(path):
    """Every table's rows, in key order (the build's times are not stored)."""
    con = sqlite3.connect(path)
    out = {}
    for (name,) in con.execute("SELECT name FROM sqlite_master WHERE type = 'table' ORDER BY name"):
        out[name] = con.execute(f"SELECT * FROM {name} ORDER BY 1, 2").fetchall()
    con.close()
    return out


def test_build_equals_the_cli_build(samples, tmp_path):
    mine, theirs = str(tmp_path / "py.sqlite"), str(tmp_path / "cli.sqlite")
    seen = []
    db = segue.build(mine, [str(samples)], threshold=0.3, mirror=True, clusters=6, progress=lambda stage, done, total: seen.append((stage, done, total)))
    run_cli("build", theirs, samples, "--threshold", "0.3", "--mirror", "--clusters", "6")
    a, b = tables(mine), tables(theirs)
    assert a.keys() == b.keys() and "transitions" in a
    for name in a:
        assert a[name] == b[name], name
    assert seen and seen[-1][1] == seen[-1][2]  # progress reached its end
    info = db.info
    assert info["transitions"] == len(a["transitions"]) and info["times"]["total"] > 0
    assert info["parameters"]["threshold"] == 0.3 and info["parameters"]["mirror"] is True
    assert len(db.clips) == 10 and sum(n.endswith("_mirror") for n in db.clips) == 5


def test_bandai_build_equals_the_cli_build(tmp_path):
    d = shared("mocap", "bandai-namco")
    files = sorted(str(p) for p in d.glob("*walk*normal_00[1-3].bvh"))
    mine, theirs = str(tmp_path / "py.sqlite"), str(tmp_path / "cli.sqlite")
    segue.build(mine, files)
    run_cli("build", theirs, *files)
    assert tables(mine) == tables(theirs)


def test_queries(sample_db, samples):
    db = sample_db
    assert db.num_frames == sum(db.info["clip_frames"])
    options = db.transitions("walk", 30)
    assert options == json.loads(run_cli("transitions", db.path, "--clip", "walk", "--frame", "30", "--json").stdout)
    assert options == sorted(options, key=lambda o: -o["probability"])
    arr = db.transition_arrays()
    assert len(arr["from_row"]) == db.num_transitions
    assert (np.diff(arr["from_row"]) >= 0).all() and (arr["probability"] > 0).all()
    row = db.row("walk", 30)
    assert db.clip_frame(row) == ("walk", 30)
    mine = {(int(t), round(float(p), 5)) for f, t, p in zip(arr["from_row"], arr["to_row"], arr["probability"]) if f == row}
    theirs = {(db.row(o["clip"], o["frame"]), round(o["probability"], 5)) for o in options}
    assert mine == theirs
    m = db.matrix()
    assert m.shape == (len(db.clips), len(db.clips)) and m.sum() == db.num_transitions
    assert db.contacts.shape == (db.num_frames,) and db.component.shape == (db.num_frames,)
    assert db.clusters.max() < db.num_clusters and db.match_features.shape[0] == db.num_frames
    walk = db.clip("walk")
    assert len(walk) == db.info["clip_frames"][db.clips.index("walk")] and walk.source_rows[0] == db.row("walk", 0)


def test_add_prune_and_tags_equal_the_cli(samples, tmp_path):
    files = sorted(str(p) for p in samples.glob("*.bvh"))
    one, steps, cli = str(tmp_path / "one.sqlite"), str(tmp_path / "steps.sqlite"), str(tmp_path / "cli.sqlite")
    segue.build(one, files)
    db = segue.build(steps, files[:2])
    db.add(files[2:])
    assert tables(one) == tables(steps)
    db.prune(0.5)
    run_cli("build", cli, *files)
    run_cli("prune", cli, "--threshold", "0.5")
    assert tables(cli) == tables(steps)
    assert db.info["min_probability"] == 0.5
    db.tag("walk", "exclude", frames=(0, 20))
    run_cli("tag", cli, "--clip", "walk", "--frames", "0:20", "--tag", "exclude")
    assert [t for t in db.tags if t["tag"] == "exclude"] == [{"clip": "walk", "frames": (0, 20), "tag": "exclude"}]
    assert {"clip": "run", "frames": (0, 150), "tag": "run"} in db.tags  # the samples' own tags (run.tags.json)
    assert tables(cli) == tables(steps)


def test_database_errors(samples, tmp_path):
    with pytest.raises(segue.Error, match="thresh"):
        segue.build(str(tmp_path / "x.sqlite"), [str(samples)], thresh=0.2)  # unknown option, named
    with pytest.raises(segue.Error):
        segue.build(str(tmp_path / "x.sqlite"), [str(samples)], threshold=7)
    with pytest.raises(segue.Error):
        segue.build(str(tmp_path / "x.sqlite"), [str(samples)], weights={"Hips": float("nan")})
    not_db = tmp_path / "notes.sqlite"
    not_db.write_text("precious")
    with pytest.raises(segue.Error) as e:
        segue.open(str(not_db))
    assert e.value.file == str(not_db)
    with pytest.raises(segue.Error) as e:
        segue.build(str(not_db), [str(samples)])
    assert not_db.read_text() == "precious"
    db = segue.build(str(tmp_path / "ok.sqlite"), [str(samples)])
    with pytest.raises(segue.Error, match="walk"):
        db.transitions("wlak", 3)  # the closest names are offered
    with pytest.raises(segue.Error):
        db.row("walk", 10**6)


def test_long_calls_release_the_gil(samples, tmp_path):
    """A Python thread runs while build() works: with the GIL held it could not tick at all."""
    files = [str(p) for p in samples.glob("*.bvh")]
    ticks, done = [0], threading.Event()

    def work():
        segue.build(str(tmp_path / "gil.sqlite"), files, mirror=True, jobs=1)
        done.set()

    t = threading.Thread(target=work)
    t0 = time.perf_counter()
    t.start()
    while not done.is_set():
        ticks[0] += 1
        time.sleep(0.001)
    t.join()
    elapsed = time.perf_counter() - t0
    assert elapsed > 0.02 and ticks[0] > 5, (elapsed, ticks[0])


def test_a_progress_callback_that_raises_stops_nothing_half_way(samples, tmp_path):
    def boom(stage, done, total):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        segue.build(str(tmp_path / "p.sqlite"), [str(samples)], progress=boom)
    # The build stopped at its next stage, before writing: no file, no temporary left.
    assert not (tmp_path / "p.sqlite").exists()
    assert not [p for p in tmp_path.iterdir() if ".tmp" in p.name]


def test_ctrl_c_during_a_build_leaves_the_old_database(samples, tmp_path):
    """Ctrl-C (here raised by the progress callback, as Python raises it in any code) stops the
    build before it writes: the database stays what it was (it was replaced, then the
    KeyboardInterrupt arrived)."""
    path = str(tmp_path / "kept.sqlite")
    old = segue.build(path, [str(samples)])
    clips = len(old.info["clips"])

    def interrupt(stage, done, total):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        segue.build(path, [str(samples / "walk.bvh")], progress=interrupt)
    assert len(segue.open(path).info["clips"]) == clips
