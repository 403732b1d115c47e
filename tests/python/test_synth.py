"""Synthesis and the controllers from Python: the same motion as `segue synth` for the same inputs."""
import json
import math

import numpy as np
import pytest

import segue
from conftest import run_cli, shared

# What differs between two runs of the same synthesis: wall times.
TIMES = {"seconds_taken", "planning_seconds", "step_ms_mean", "step_ms_max", "query_us_mean", "query_us_p99", "query_us_max"}


def without_times(d):
    if isinstance(d, dict):
        return {k: without_times(v) for k, v in d.items() if k not in TIMES}
    if isinstance(d, list):
        return [without_times(v) for v in d]
    return d


def same_as_cli(db, tmp_path, cli_args, **kw):
    clip, report = segue.synth(db, **kw)
    mine, theirs, rep = tmp_path / "py.bvh", tmp_path / "cli.bvh", tmp_path / "report.json"
    segue.save(clip, str(mine))
    run_cli("synth", db.path, "--out", theirs, "--report", rep, *cli_args)
    assert mine.read_text() == theirs.read_text()
    assert without_times(report) == without_times(json.loads(rep.read_text()))
    return clip, report


@pytest.mark.parametrize("seed", [1, 7])
def test_random_walks_equal_the_cli(sample_db, tmp_path, seed):
    clip, report = same_as_cli(sample_db, tmp_path, ["--seed", seed, "--seconds", 8], seed=seed, seconds=8)
    assert report["mode"] == "random" and len(clip) == 240 and len(clip.source_rows) == len(clip)


def test_joins_feet_and_base_equal_the_cli(sample_db, samples, tmp_path):
    same_as_cli(sample_db, tmp_path, ["--seed", 3, "--seconds", 6, "--blend", "frames:6", "--fix-feet"], seed=3, seconds=6, blend="frames:6", fix_feet=True)
    clip, _ = same_as_cli(sample_db, tmp_path, ["--mode", "base", "--clip", "run", "--skeleton", "humanoid", "--free-feet"], mode="base", clip="run",
                          skeleton="humanoid", fix_feet=False)
    mine, stored = clip.positions()[0], sample_db.clip("run").positions()[0]
    np.testing.assert_allclose(mine - mine[0] * [1, 0, 1], stored - stored[0] * [1, 0, 1], atol=1e-6)  # placed at the origin, the same pose
    # By default the output is on the rig the clips came from: the sample's own joints and pose.
    on_rig, _ = same_as_cli(sample_db, tmp_path, ["--mode", "base", "--clip", "run", "--free-feet"], mode="base", clip="run", fix_feet=False)
    source = segue.load(str(samples / "run.bvh"))
    assert on_rig.skeleton.names == source.skeleton.names
    mine, theirs = on_rig.positions(), source.positions()
    np.testing.assert_allclose(mine - mine[0, 0] * [1, 0, 1], theirs - theirs[0, 0] * [1, 0, 1], atol=1e-3)


def test_a_plan_equals_the_cli(sample_db, tmp_path):
    to = sample_db.transitions("walk", 60)[0]
    plan = [{"from_clip": "walk", "from_frame": 60, "to_clip": to["clip"], "to_frame": to["frame"]}]
    (tmp_path / "plan.json").write_text(json.dumps({"transitions": plan}))
    _, report = same_as_cli(sample_db, tmp_path, ["--plan", tmp_path / "plan.json", "--seconds", 5], plan=plan, seconds=5)
    assert report["mode"] == "plan" and report["transitions"][0]["to_frame"] == to["frame"]


def test_paths_equal_the_cli(sample_db, tmp_path):
    _, report = same_as_cli(sample_db, tmp_path, ["--path-shape", "circle:3"], path="circle:3")
    assert report["path"]["completed"] and report["path"]["rms_m"] < 0.3
    points = [[0, 0], [0, 3], [2, 5], [4, 5]]
    (tmp_path / "path.json").write_text(json.dumps({"points": points}))
    same_as_cli(sample_db, tmp_path, ["--path", tmp_path / "path.json"], path=points)


def test_steer_and_match_scripts_equal_the_cli(sample_db, tmp_path):
    script = [(0, 0, 1.3), (2, 90, 1.3), (4, -45, 1.0)]
    (tmp_path / "steer.txt").write_text("".join(f"{t} {d} {s}\n" for t, d, s in script))
    _, report = same_as_cli(sample_db, tmp_path, ["--steer", tmp_path / "steer.txt", "--seconds", 6], steer=script, seconds=6)
    assert report["mode"] == "steer" and len(report["steering"]["settle_seconds"]) == 3
    _, report = same_as_cli(sample_db, tmp_path, ["--mode", "match", "--steer", tmp_path / "steer.txt", "--seconds", 6], mode="match", steer=script, seconds=6)
    assert report["matching"]["searches"] > 10


def test_walk_and_search_options(sample_db):
    calm, calm_report = segue.synth(sample_db, seconds=10, seed=2, min_segment=2.0, mean_segment=4.0)
    busy, busy_report = segue.synth(sample_db, seconds=10, seed=2, min_segment=0.2, mean_segment=0.3)
    assert len(calm_report["transitions"]) < len(busy_report["transitions"])
    gaps = np.diff([t["time"] for t in calm_report["transitions"]])
    assert (gaps >= 2.0 - 1e-6).all()
    _, narrow = segue.synth(sample_db, path="s:6", beam=2)
    _, wide = segue.synth(sample_db, path="s:6", beam=64)
    assert wide["path"]["rms_m"] != narrow["path"]["rms_m"]  # the beam is used (wider is not always closer: progress is rewarded too)
    with pytest.raises(segue.Error, match="beam"):
        segue.synth(sample_db, path="s:6", beam=0)


def test_synth_errors(sample_db):
    with pytest.raises(segue.Error, match="mode"):
        segue.synth(sample_db, mode="dance")
    with pytest.raises(segue.Error, match="plan"):
        segue.synth(sample_db, mode="plan")
    with pytest.raises(segue.Error):
        segue.synth(sample_db, clip="nothing_like_it")
    with pytest.raises(segue.Error, match="blend"):
        segue.synth(sample_db, blend="smoothly")
    with pytest.raises(segue.Error):
        segue.synth(sample_db, plan=[{"from_clip": "walk", "from_frame": 5}])
    with pytest.raises(segue.Error, match="steering"):
        segue.synth(sample_db, mode="steer", steer=[(0, 0, 1)], steering={"horizonn": 1})


def test_a_thousand_steering_steps_from_python(sample_db):
    s = segue.Steering(sample_db, record=True)
    for k in range(1000):
        s.step(yaw=math.pi / 2 if k >= 300 else 0.0, speed=1.3)  # along +Z, then turn toward +X
    assert s.frames == 1000 and s.steps == 1000  # one frame per step, the start pose not one
    clip = s.clip()
    assert len(clip) == 1000 and (clip.source_rows >= 0).all() and clip.name == "steered"
    root = clip.root_positions
    unit = 1.0 / 100  # the samples are in centimetres
    late = (root[-1] - root[700]) * unit
    assert late[0] > 3.0 and abs(late[2]) < 0.5 * late[0], late  # heading +X, at about walking speed
    assert s.rotations.shape == (clip.num_joints, 4) and len(s.root_position) == 3
    np.testing.assert_allclose(s.rotations, clip.rotations[-1])


def test_matching_steps(sample_db):
    m = segue.Matching(sample_db, tuning={"search_interval": 0.1})
    for _ in range(300):
        m.step(yaw=-math.pi / 2, speed=1.3)
    assert m.searches >= 25 and m.query_us_mean > 0
    x, z, yaw = m.ground
    assert x < -1.0
    with pytest.raises(segue.Error):
        m.step(yaw=0, speed=-1)
    with pytest.raises(segue.Error, match="record"):
        m.clip()
    recorded = segue.Matching(sample_db, record=True)
    for _ in range(10):
        recorded.step(yaw=0.0, speed=1.3)
    assert recorded.frames == 10 and recorded.clip().name == "matched"


def test_evaluate_equals_the_cli(tmp_path):
    """segue.evaluate gives `segue eval --json`'s figures on held-out Bandai clips."""
    d = shared("mocap", "bandai-namco")
    train = sorted(str(p) for p in d.glob("dataset-2_walk_normal_00[1-4].bvh"))
    held = sorted(str(p) for p in d.glob("dataset-2_walk_normal_00[5-6].bvh"))
    db = str(tmp_path / "train.sqlite")
    run_cli("build", db, *train)
    mine = segue.evaluate(db, held, gaps=[15], walks=1)
    run_cli("eval", db, "--held-out", *held, "--gaps", "15", "--walks", "1", "--json", str(tmp_path / "e.json"))
    theirs = json.loads((tmp_path / "e.json").read_text())
    assert mine == theirs
    by = {r["method"]: r for r in mine["inbetween"]}
    assert set(by) == {"zero-velocity", "interpolation", "graph", "matching"}
    assert by["graph"]["l2p"] < by["zero-velocity"]["l2p"]
    refused = run_cli("eval", db, "--held-out", train[0], check=False)
    assert refused.returncode == 1 and "held-out clips must be ones it was not built from" in refused.stderr
