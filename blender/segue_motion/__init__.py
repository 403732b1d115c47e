"""segue for Blender: build or open a motion database and synthesize motion onto an armature.

The panel is in the 3D View's sidebar (N), tab "segue". It uses the segue Python module
(`import segue`): installed into the system's dist-packages by `cmake --install`, or found through
the add-on's preference "segue module folder" (a build tree's python/ folder).
"""
import math
import os
import sys
import tempfile

import bpy
from bpy.props import BoolProperty, CollectionProperty, EnumProperty, FloatProperty, IntProperty, PointerProperty, StringProperty

bl_info = {
    "name": "segue motion synthesis",
    "author": "segue",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "3D View > Sidebar > segue",
    "description": "Motion graphs from motion capture: random walks, paths drawn as curves and chosen transitions, retargeted onto the selected armature",
    "category": "Animation",
}

_databases = {}  # path -> segue.Database, opened once per session
last_clip = None  # the clip the last synthesis keyed (retargeted onto the armature), for scripts


def _segue():
    """The segue module, from the preference's folder when one is set."""
    prefs = bpy.context.preferences.addons[__package__].preferences if __package__ in bpy.context.preferences.addons else None
    folder = (prefs.module_path if prefs else "") or os.environ.get("SEGUE_PYTHONPATH", "")
    if folder and folder not in sys.path:
        sys.path.insert(0, bpy.path.abspath(folder))
    import segue

    return segue


def _refused(op, error):
    """An operator's answer to bad input: the message in Blender's status bar, nothing changed."""
    op.report({"ERROR"}, str(error))
    return {"CANCELLED"}


def _describe(db):
    return f"{len(db.clips)} clips, {db.num_frames} frames, {db.num_transitions} transitions"


def _database(settings):
    segue = _segue()
    path = bpy.path.abspath(settings.db_path)
    if path not in _databases:
        _databases[path] = segue.open(path)
    return _databases[path]


class SeguePreferences(bpy.types.AddonPreferences):
    bl_idname = __package__
    module_path: StringProperty(name="segue module folder", subtype="DIR_PATH",
                                description="Folder holding the segue package (a build's python/ folder); empty: the installed module")

    def draw(self, context):
        self.layout.prop(self, "module_path")


class SeguePlanStep(bpy.types.PropertyGroup):
    from_clip: StringProperty(name="From clip")
    from_frame: IntProperty(name="From frame", min=0)
    to_clip: StringProperty(name="To clip")
    to_frame: IntProperty(name="To frame", min=0)


def _is_curve(self, obj):
    return obj.type == "CURVE"


class SegueSettings(bpy.types.PropertyGroup):
    motion_folder: StringProperty(name="Motion files", subtype="DIR_PATH", description="Folder of .bvh, .amc, .fbx or .glb files (searched recursively)")
    db_path: StringProperty(name="Database", subtype="FILE_PATH", default="//motion.sqlite", description="The motion database file (.sqlite)")
    threshold: FloatProperty(name="Threshold", default=0.2, min=0.001, max=1.0, description="Transitions kept with probability at least this")
    mirror: BoolProperty(name="Mirror clips", default=False, description="Also store every clip mirrored")
    at_contact_changes: BoolProperty(name="Transitions at footsteps", default=False,
                                     description="Transitions only where a foot plants or lifts: builds big libraries in a fraction of the time, with fewer transitions")
    mode: EnumProperty(name="Mode", items=[("random", "Walk", "A random walk over the transitions"),
                                           ("path", "Curve", "Follow a curve object drawn in the scene"),
                                           ("plan", "Plan", "The transitions listed below, in order")], default="random")
    curve: PointerProperty(name="Curve", type=bpy.types.Object, poll=_is_curve, description="A Bezier or NURBS curve to follow (its first spline, on the ground)")
    start_clip: StringProperty(name="Start clip", description="Clip to start from (empty: the database's first in its largest component)")
    seconds: FloatProperty(name="Seconds", default=10.0, min=0.0, max=3600.0, description="Length (random walk and plan: this; follow curve: at most this, 0 as long as the curve needs)")
    seed: IntProperty(name="Seed", default=1, min=0)
    join: EnumProperty(name="Joins", items=[("inertialize", "Inertialize", "Offsets at a join decay over the half-life"),
                                            ("frames", "Cross-fade", "In-between frames cross-faded")], default="inertialize")
    half_life: FloatProperty(name="Half-life", default=0.1, min=0.001, max=10.0, description="Seconds for join offsets to halve")
    in_between: IntProperty(name="Frames", default=8, min=0, max=120)
    fix_feet: BoolProperty(name="Lock feet", default=True, description="Feet in contact stay planted (two-bone IK)")
    plan: CollectionProperty(type=SeguePlanStep)
    plan_index: IntProperty()
    status: StringProperty()


def _path_of(context, settings, metres_per_unit, scale):
    """The curve's first spline as ground points for segue.synth. World (x, y) -> segue (x, -y); the
    synthesized root is in the database's unit (metres_per_unit) and retargeting multiplies it by
    `scale` into scene units, so the points are scaled by metres_per_unit / scale for the armature's
    root to land on the curve."""
    obj = settings.curve
    depsgraph = context.evaluated_depsgraph_get()
    ev = obj.evaluated_get(depsgraph)
    mesh = ev.to_mesh()
    try:
        pts = [obj.matrix_world @ v.co for v in mesh.vertices]
        # Order along the spline: walk the edges from an end.
        nbr = {i: [] for i in range(len(pts))}
        for e in mesh.edges:
            a, b = e.vertices
            nbr[a].append(b)
            nbr[b].append(a)
        start = next((i for i, n in nbr.items() if len(n) == 1), 0)
        order, seen = [start], {start}
        while True:
            nxt = [n for n in nbr[order[-1]] if n not in seen]
            if not nxt:
                break
            order.append(nxt[0])
            seen.add(nxt[0])
        pts = [pts[i] for i in order]
    finally:
        ev.to_mesh_clear()
    k = metres_per_unit / scale
    return [[p.x * k, -p.y * k] for p in pts]


class SEGUE_OT_build(bpy.types.Operator):
    bl_idname = "segue.build_database"
    bl_label = "Build database"
    bl_description = "Build a motion database from the motion files' folder"

    def execute(self, context):
        s = context.scene.segue
        segue = _segue()
        path = bpy.path.abspath(s.db_path)
        folder = bpy.path.abspath(s.motion_folder)
        try:
            wm = context.window_manager
            db = segue.build(path, [folder], threshold=s.threshold, mirror=s.mirror,
                             transitions_at="contact_changes" if s.at_contact_changes else "every_frame",
                             progress=lambda stage, done, total: wm.progress_update(done))
        except segue.Error as e:
            return _refused(self, e)
        _databases[path] = db
        s.status = f"{_describe(db)} ({db.info['times']['total']:.2f} s)"
        self.report({"INFO"}, s.status)
        return {"FINISHED"}


class SEGUE_OT_open(bpy.types.Operator):
    bl_idname = "segue.open_database"
    bl_label = "Open database"

    def execute(self, context):
        s = context.scene.segue
        segue = _segue()
        path = bpy.path.abspath(s.db_path)
        _databases.pop(path, None)
        try:
            db = _database(s)
        except segue.Error as e:
            return _refused(self, e)
        s.status = _describe(db)
        return {"FINISHED"}


class SEGUE_OT_plan_add(bpy.types.Operator):
    bl_idname = "segue.plan_add"
    bl_label = "Add step"
    bl_description = "Add a step after the last: from the last step's target a little later, to its best transition"

    def execute(self, context):
        s = context.scene.segue
        segue = _segue()
        try:
            db = _database(s)
            if s.plan:
                last = s.plan[-1]
                clip, frame = last.to_clip, last.to_frame + int(round(db.clip(last.to_clip).fps))
            else:
                clip, frame = (s.start_clip or db.clips[0]), 15
            n = db.info["clip_frames"][db.clips.index(clip)] if clip in db.clips else 0
            options = []
            for f in range(min(frame, max(0, n - 1)), n):
                options = db.transitions(clip, f)
                options = [o for o in options if not (o["clip"] == clip and abs(o["frame"] - f) < 10)]
                if options:
                    frame = f
                    break
        except (segue.Error, ValueError) as e:
            return _refused(self, e)
        if not options:
            self.report({"WARNING"}, f"no transition leaves '{clip}' after frame {frame}")
            return {"CANCELLED"}
        step = s.plan.add()
        step.from_clip, step.from_frame, step.to_clip, step.to_frame = clip, frame, options[0]["clip"], options[0]["frame"]
        return {"FINISHED"}


class SEGUE_OT_plan_remove(bpy.types.Operator):
    bl_idname = "segue.plan_remove"
    bl_label = "Remove step"

    def execute(self, context):
        s = context.scene.segue
        if s.plan:
            s.plan.remove(min(s.plan_index, len(s.plan) - 1))
        return {"FINISHED"}


class SEGUE_OT_synthesize(bpy.types.Operator):
    bl_idname = "segue.synthesize"
    bl_label = "Synthesize onto armature"
    bl_description = "Synthesize motion from the database, retarget it onto the selected armature and make it the armature's Action"

    @classmethod
    def poll(cls, context):
        return context.active_object is not None and context.active_object.type == "ARMATURE"

    def execute(self, context):
        from . import armature

        s = context.scene.segue
        segue = _segue()
        obj = context.active_object
        try:
            db = _database(s)
            with tempfile.TemporaryDirectory() as d:
                target = os.path.join(d, f"{bpy.path.clean_name(obj.name)}.bvh")
                with open(target, "w") as f:
                    f.write(armature.armature_bvh(obj))
                kw = dict(seed=s.seed, fix_feet=s.fix_feet, half_life=s.half_life, clip=s.start_clip,
                          blend="inertialize" if s.join == "inertialize" else f"frames:{s.in_between}")
                if s.mode == "path":
                    if s.curve is None:
                        raise ValueError("choose a curve object to follow")
                    # The retargeting's root scale, from the first frame of a stored clip.
                    _, probe = segue.retarget(db.clip(db.clips[0]).slice(0, 2), target)
                    unit = db.info["parameters"].get("length_unit")
                    if not unit:
                        raise ValueError("the database does not say its length unit: rebuild it")
                    kw.update(mode="path", path=_path_of(context, s, unit, probe["scale"]), seconds=s.seconds if s.seconds > 0 else None)
                elif s.mode == "plan":
                    if not s.plan:
                        raise ValueError("add at least one step to the plan")
                    kw.update(mode="plan", seconds=s.seconds if s.seconds > 0 else None, plan=[{"from_clip": p.from_clip, "from_frame": p.from_frame, "to_clip": p.to_clip, "to_frame": p.to_frame} for p in s.plan])
                    kw.pop("clip")
                else:
                    if s.seconds <= 0:
                        raise ValueError("a random walk needs a length in seconds")
                    kw.update(mode="random", seconds=s.seconds)
                clip, report = segue.synth(db, **kw)
                fps = context.scene.render.fps / context.scene.render.fps_base
                if abs(clip.fps - fps) > 1e-4 * fps:  # a file saying 0.033333 s is 30 fps
                    clip = clip.resample(fps)
                moved, rep = segue.retarget(clip, target, fix_feet=s.fix_feet)
            action = armature.write_action(obj, moved, f"segue_{s.mode}_{s.seed}", frame_start=context.scene.frame_start)
            global last_clip
            last_clip = moved
            context.scene.frame_end = context.scene.frame_start + len(moved) - 1
        except (segue.Error, ValueError) as e:
            return _refused(self, e)
        s.status = (f"{action.name}: {len(moved)} frames, {len(report['transitions'])} transitions, discontinuity max {report['discontinuity_max']:.2f}, "
                    f"foot skate {report['foot_skate_mean_cm_per_frame']:.2f} cm/frame" + (f", path RMS {report['path']['rms_m']:.3f} m" if s.mode == "path" else ""))
        self.report({"INFO"}, s.status)
        return {"FINISHED"}


class SEGUE_UL_plan(bpy.types.UIList):
    def draw_item(self, context, layout, data, item, icon, active_data, active_propname, index):
        layout.label(text=f"{item.from_clip} @{item.from_frame}  \u2192  {item.to_clip} @{item.to_frame}")


class SEGUE_PT_panel(bpy.types.Panel):
    bl_label = "segue"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "segue"

    def draw(self, context):
        s = context.scene.segue
        col = self.layout.column()
        box = col.box()
        box.label(text="Motion database", icon="FILE_FOLDER")
        box.label(text="Motion files (folder):")
        box.prop(s, "motion_folder", text="")
        box.label(text="Database file:")
        box.prop(s, "db_path", text="")
        box.prop(s, "threshold")
        box.prop(s, "mirror")
        box.prop(s, "at_contact_changes")
        row = box.row(align=True)
        row.operator("segue.build_database", text="Build", icon="MODIFIER")
        row.operator("segue.open_database", text="Open", icon="FILEBROWSER")
        box = col.box()
        box.label(text="Synthesize onto the armature", icon="ARMATURE_DATA")
        box.row().prop(s, "mode", expand=True)
        if s.mode == "path":
            box.prop(s, "curve", text="Curve")
        elif s.mode == "plan":
            box.template_list("SEGUE_UL_plan", "", s, "plan", s, "plan_index", rows=3)
            row = box.row(align=True)
            row.operator("segue.plan_add", text="Add", icon="ADD")
            row.operator("segue.plan_remove", text="Remove", icon="REMOVE")
        if s.mode != "plan":
            box.prop(s, "start_clip", text="Start")
        box.prop(s, "seconds")
        box.prop(s, "seed")
        box.prop(s, "join", text="")
        box.prop(s, "half_life" if s.join == "inertialize" else "in_between")
        box.prop(s, "fix_feet")
        box.operator("segue.synthesize", text="Synthesize", icon="PLAY")
        if s.status:
            for part in s.status.split(", "):
                col.label(text=part)


classes = (SeguePreferences, SeguePlanStep, SegueSettings, SEGUE_OT_build, SEGUE_OT_open, SEGUE_OT_plan_add, SEGUE_OT_plan_remove, SEGUE_OT_synthesize,
           SEGUE_UL_plan, SEGUE_PT_panel)


def _numpy_bool_for_gltf_import():
    """Blender 3.4's own glTF importer (File > Import > glTF 2.0) uses numpy.bool for skinned meshes,
    which NumPy 1.24 (Debian 12's) removed: importing any skinned .glb, segue's among them, then
    fails with "module 'numpy' has no attribute 'bool'". numpy.bool was an alias of bool; put it back."""
    import numpy
    if not hasattr(numpy, "bool"):
        numpy.bool = bool


def register():
    _numpy_bool_for_gltf_import()
    for c in classes:
        bpy.utils.register_class(c)
    bpy.types.Scene.segue = PointerProperty(type=SegueSettings)


def unregister():
    del bpy.types.Scene.segue
    for c in reversed(classes):
        bpy.utils.unregister_class(c)
