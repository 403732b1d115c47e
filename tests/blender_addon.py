"""The Blender add-on, headless: it installs from its zip and registers, builds a database from motion
files, follows a Bezier curve drawn in the scene with the selected armature, and keys random walks
and plans. Run by ctest as Blender.AddonFollowsACurve:

  blender -b --factory-startup --python-exit-code 1 --python tests/blender_addon.py -- ADDON_ZIP PYTHON_DIR SAMPLES_DIR SHARED_DATA [SCREENSHOT.png]

With the shared data (Bandai walks and turns, the Geno character) the armature is Geno's (FBX) and
the database Bandai's; without it, the samples' and an armature imported from the sample walk.
Prints one line "SEGUE_ADDON {json}" with what it measured.
"""
import json
import math
import os
import pathlib
import sys
import tempfile

import bpy
import addon_utils

args = sys.argv[sys.argv.index("--") + 1:]
addon_zip, python_dir, samples, shared = args[:4]
work = pathlib.Path(tempfile.mkdtemp(prefix="segue_addon_"))

bpy.ops.wm.read_factory_settings(use_empty=True)
# Install and enable from the zip, as a user would from Preferences > Add-ons > Install.
bpy.ops.preferences.addon_install(filepath=addon_zip, overwrite=True)
addon_utils.enable("segue_motion", default_set=True, handle_error=lambda e: (_ for _ in ()).throw(e))
prefs = bpy.context.preferences.addons["segue_motion"].preferences
import importlib.util  # noqa: E402

# Before its module folder is set, the add-on says how to set it (a raw ModuleNotFoundError
# traceback before): the operator is cancelled, not raised.
def refusal(op):
    """What an operator said when it refused (headless, bpy.ops raises its ERROR report)."""
    try:
        op()
    except RuntimeError as e:
        return str(e)
    raise AssertionError(f"{op} was not refused")


setup_said = None
if importlib.util.find_spec("segue") is None:
    prefs.module_path = str(work / "no_module_here")
    said = refusal(bpy.ops.segue.open_database)
    assert "segue module folder" in said and "Traceback" not in said and "ModuleNotFoundError" not in said.split("(")[0], said
    setup_said = True
prefs.module_path = python_dir
# A database path relative to a .blend never saved is refused, not written to Blender's working folder.
assert not bpy.data.filepath
bpy.context.scene.segue.db_path = "//motion.sqlite"
bpy.context.scene.segue.motion_folder = samples
assert "not saved yet" in refusal(bpy.ops.segue.build_database)
assert not os.path.exists(os.path.join(os.getcwd(), "motion.sqlite")), "the database landed in Blender's working folder"
import segue_motion  # noqa: E402

for op in (segue_motion.SEGUE_OT_synthesize, segue_motion.SEGUE_OT_plan_add, segue_motion.SEGUE_OT_plan_remove):
    assert "UNDO" in op.bl_options, op
assert hasattr(bpy.types.Scene, "segue") and hasattr(bpy.ops.segue, "synthesize"), "the add-on did not register"
# With the add-on on, Blender 3.4's own glTF importer works on NumPy 1.24 (it uses numpy.bool).
import numpy  # noqa: E402
assert hasattr(numpy, "bool"), "the add-on did not put numpy.bool back for Blender's glTF importer"

bandai = pathlib.Path(shared) / "mocap" / "bandai-namco"
geno = pathlib.Path(shared) / "characters" / "geno" / "Geno.fbx"
motions = work / "motions"
motions.mkdir()
if bandai.exists():
    for p in sorted(bandai.glob("dataset-2_walk*_normal_00[1-4].bvh")):  # walks and turns
        (motions / p.name).symlink_to(p)
    source = "bandai"
else:
    for p in pathlib.Path(samples).glob("*.bvh"):
        (motions / p.name).symlink_to(p)
    source = "samples"

if geno.exists():
    bpy.ops.import_scene.fbx(filepath=str(geno))
    character = "geno"
else:
    import io_anim_bvh.import_bvh as m  # Blender 3.4's BVH importer opens with mode 'rU' (gone in Python 3.11)
    import builtins
    m.open = lambda f, mode="r", *a, **k: builtins.open(f, mode.replace("U", ""), *a, **k)
    bpy.ops.import_anim.bvh(filepath=str(pathlib.Path(samples) / "walk.bvh"), global_scale=0.01)
    character = "sample walk (BVH import)"
arm = next(o for o in bpy.data.objects if o.type == "ARMATURE")
bpy.context.view_layer.objects.active = arm
arm.select_set(True)
if arm.animation_data:
    arm.animation_data.action = None
scene = bpy.context.scene
scene.render.fps = 30
s = scene.segue
s.motion_folder = str(motions)
s.db_path = str(work / "motion.sqlite")
assert bpy.ops.segue.build_database() == {"FINISHED"}, s.status
print("built:", s.status)
# "Transitions at footsteps" builds with --transitions-at contact_changes, stored with the file.
s.db_path = str(work / "footsteps.sqlite")
s.at_contact_changes = True
assert bpy.ops.segue.build_database() == {"FINISHED"}, s.status
import sqlite3
stored = json.loads(sqlite3.connect(str(work / "footsteps.sqlite")).execute("SELECT value FROM meta WHERE key = 'parameters'").fetchone()[0])
assert stored["transitions_at"] == "contact_changes", stored
print("built at footsteps:", s.status)
s.at_contact_changes = False
s.db_path = str(work / "motion.sqlite")

# A curve drawn in the scene: an open Bezier, about 9 m, turning left then right.
curve = bpy.data.curves.new("path", "CURVE")
curve.dimensions = "3D"
spline = curve.splines.new("BEZIER")
pts = [(0, 0), (0.5, -3), (2.5, -5.5), (3.5, -8.5)]
spline.bezier_points.add(len(pts) - 1)
for bp, (x, y) in zip(spline.bezier_points, pts):
    bp.co = (x, y, 0)
    bp.handle_left_type = bp.handle_right_type = "AUTO"
curve_obj = bpy.data.objects.new("path", curve)
scene.collection.objects.link(curve_obj)
s.mode = "path"
s.curve = curve_obj
s.seconds = 0
s.fix_feet = True
bpy.context.view_layer.objects.active = arm
assert bpy.ops.segue.synthesize() == {"FINISHED"}, s.status
print("path:", s.status)
action = arm.animation_data.action

# The armature's evaluated root path against the curve, frame by frame (world space, on the ground).
dg = bpy.context.evaluated_depsgraph_get()
ev = curve_obj.evaluated_get(dg)
mesh = ev.to_mesh()
poly = [curve_obj.matrix_world @ v.co for v in mesh.vertices]
ev.to_mesh_clear()


def dist(p):
    best = 1e9
    for a, b in zip(poly, poly[1:]):
        ax, ay, bx, by = a.x, a.y, b.x, b.y
        dx, dy = bx - ax, by - ay
        t = max(0.0, min(1.0, ((p.x - ax) * dx + (p.y - ay) * dy) / max(dx * dx + dy * dy, 1e-12)))
        best = min(best, math.hypot(p.x - ax - t * dx, p.y - ay - t * dy))
    return best


root = arm.pose.bones[arm.data.bones[0].name] if arm.data.bones[0].parent is None else next(b for b in arm.pose.bones if b.parent is None)
first, last = int(action.frame_range[0]), int(action.frame_range[1])
d = []
for f in range(first, last + 1):
    scene.frame_set(f)
    d.append(dist(arm.matrix_world @ root.head))
rms = math.sqrt(sum(x * x for x in d) / len(d))
end = arm.matrix_world @ root.head  # at the last frame
reached = math.hypot(end.x - poly[-1].x, end.y - poly[-1].y)
# Every bone where segue's forward kinematics puts its joint: the Action says what segue made.
import numpy as np
import segue_motion
from segue_motion import armature as conv

clip = segue_motion.last_clip
P = conv.to_blender(clip.positions())
joint_error = 0.0
for f in range(first, last + 1, 20):
    scene.frame_set(f)
    for j, name in enumerate(clip.skeleton.names):
        head = arm.matrix_world @ arm.pose.bones[name].head
        joint_error = max(joint_error, float(np.linalg.norm(np.array(head) - P[f - first, j])))

# A random walk and a plan key Actions too.
s.mode = "random"
s.seconds = 4
assert bpy.ops.segue.synthesize() == {"FINISHED"}, s.status
random_frames = int(arm.animation_data.action.frame_range[1] - arm.animation_data.action.frame_range[0]) + 1
first_action = arm.animation_data.action
s.mode = "plan"
for _ in range(4):  # a plan grows step by step (on Bandai it stopped after one)
    assert bpy.ops.segue.plan_add() == {"FINISHED"}, f"plan step {len(s.plan) + 1}"
assert bpy.ops.segue.synthesize() == {"FINISHED"}, s.status
print("plan:", s.status)
# Steering by the graph and by motion matching, from the panel's script.
s.seconds = 6
s.steer_script = "0 0 1.3; 2 90 1.3"
modes = {}
for mode in ("steer", "match"):
    s.mode = mode
    assert bpy.ops.segue.synthesize() == {"FINISHED"}, s.status
    modes[mode] = int(arm.animation_data.action.frame_range[1] - arm.animation_data.action.frame_range[0]) + 1
    print(mode + ":", s.status)
s.steer_script = "0 zero 1.3"
assert "expected TIME DIRECTION SPEED" in refusal(bpy.ops.segue.synthesize)
# Every Action made is kept: each has a fake user, so saving the .blend keeps the earlier ones.
assert first_action.use_fake_user and first_action.name in bpy.data.actions
bones = len(arm.data.bones)

saved = work / "scene.blend"
bpy.ops.wm.save_as_mainfile(filepath=str(saved))
bpy.ops.wm.open_mainfile(filepath=str(saved))
kept = sorted(a.name for a in bpy.data.actions if a.name.startswith("segue_"))
assert len(kept) >= 5, kept
result = {"source": source, "character": character, "bones": bones, "path_frames": len(d), "path_rms_m": round(rms, 4),
          "path_max_m": round(max(d), 4), "end_from_curve_end_m": round(reached, 3), "joint_error_max_m": round(joint_error, 5), "random_frames": random_frames,
          "plan_steps": 4, "steer_frames": modes["steer"], "match_frames": modes["match"], "actions_kept_after_save": len(kept), "setup_error_said": setup_said}
print("SEGUE_ADDON " + json.dumps(result))
assert joint_error < 0.005, f"a bone is {joint_error:.4f} m from where segue put its joint"
assert rms < 0.3, f"the root path is {rms:.3f} m RMS from the curve (limit 0.3 m)"
assert abs(random_frames - 4 * 30) <= 1, random_frames
assert abs(modes["steer"] - 6 * 30) <= 1 and abs(modes["match"] - 6 * 30) <= 1, modes
