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


class SetupError(Exception):
    """What the add-on needs before it can work (the module, a saved .blend): said, not a traceback."""


def _segue():
    """The segue module, from the preference's folder when one is set. A SetupError that says how to
    get it when it cannot be imported (a raw ModuleNotFoundError traceback before)."""
    prefs = bpy.context.preferences.addons[__package__].preferences if __package__ in bpy.context.preferences.addons else None
    folder = (prefs.module_path if prefs else "") or os.environ.get("SEGUE_PYTHONPATH", "")
    if folder:
        folder = bpy.path.abspath(folder)
        if folder not in sys.path:
            sys.path.insert(0, folder)
    try:
        import segue
    except ImportError as e:
        where = f"'{folder}' does not hold it" if folder else "no module folder is set"
        raise SetupError(f"the segue Python module is not found ({where}): set Edit > Preferences > Add-ons > segue motion synthesis > "
                         f"'segue module folder' to a segue build's python/ folder, or install segue (cmake --install BUILD --prefix /usr) ({e})") from None
    return segue


def _file(path, what):
    """An absolute path for a property's file. A path relative to the .blend (//...) in a .blend never
    saved would land in Blender's working folder without a word: refused instead."""
    if path.startswith("//") and not bpy.data.filepath:
        raise SetupError(f"the {what} '{path}' is relative to the .blend, which is not saved yet: save the .blend first, or give an absolute path")
    return bpy.path.abspath(path)


def _refused(op, error):
    """An operator's answer to bad input: the message in Blender's status bar, nothing changed."""
    op.report({"ERROR"}, str(error))
    return {"CANCELLED"}


def _describe(db):
    return f"{len(db.clips)} clips, {db.num_frames} frames, {db.num_transitions} transitions"


def _database(settings):
    segue = _segue()
    path = _file(settings.db_path, "database")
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
                                           ("plan", "Plan", "The transitions listed below, in order"),
                                           ("steer", "Steer", "Steer by the graph's transitions, following the steering script"),
                                           ("match", "Match", "Motion matching, following the steering script (or the curve, with Along the curve)")],
                       default="random")
    steer_script: StringProperty(name="Steering", default="0 0 1.3; 4 90 1.3; 8 -45 3.5",
                                 description="Requests 'TIME DIRECTION SPEED' separated by ';': seconds, degrees (0 = the scene's -Y, segue's +Z; 90 = +X), metres per second")
    match_curve: BoolProperty(name="Along the curve", default=False, description="Match mode: follow the curve object at the path speed instead of the script")
    path_speed: FloatProperty(name="Speed", default=1.3, min=0.1, max=10.0, description="Metres per second along the curve (match mode)")
    curve: PointerProperty(name="Curve", type=bpy.types.Object, poll=_is_curve, description="A Bezier or NURBS curve to follow (its first spline, on the ground)")
    start_clip: StringProperty(name="Start clip", description="Clip to start from (empty: the clip nearest the requested speed, a walk by default)")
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
    bl_options = {"REGISTER"}  # writes a file, not the scene: nothing to undo

    def execute(self, context):
        s = context.scene.segue
        wm = context.window_manager
        try:
            segue = _segue()
            path = _file(s.db_path, "database")
            folder = _file(s.motion_folder, "motion folder")
            wm.progress_begin(0, 1000)
            try:
                def progress(stage, done, total):
                    wm.progress_update(int(1000 * done / total) if total else 0)

                db = segue.build(path, [folder], threshold=s.threshold, mirror=s.mirror,
                                 transitions_at="contact_changes" if s.at_contact_changes else "every_frame", progress=progress)
            finally:
                wm.progress_end()
        except (SetupError, ValueError) as e:  # segue.Error is a ValueError
            return _refused(self, e)
        _databases[path] = db
        s.status = f"{_describe(db)} ({db.info['times']['total']:.2f} s)"
        self.report({"INFO"}, s.status)
        return {"FINISHED"}


class SEGUE_OT_open(bpy.types.Operator):
    bl_idname = "segue.open_database"
    bl_label = "Open database"
    bl_options = {"REGISTER"}

    def execute(self, context):
        s = context.scene.segue
        try:
            _segue()  # the module first: without it nothing else can be said
            _databases.pop(_file(s.db_path, "database"), None)
            db = _database(s)
        except (SetupError, ValueError) as e:  # segue.Error is a ValueError
            return _refused(self, e)
        s.status = _describe(db)
        return {"FINISHED"}


def _next_step(db, clip, earliest, preferred):
    """A frame of `clip` at or after `earliest` with a transition that leaves it (not a jump of a few
    frames within itself), and that transition, best first: from `preferred` on, else the frames
    between (a plan grows past short clips, where a step a second later ran off the clip's end).
    (frame, option) or None."""
    n = db.info["clip_frames"][db.clips.index(clip)]
    preferred = max(earliest, min(preferred, n - 1))
    for frames in (range(preferred, n), range(earliest, preferred)):
        for f in frames:
            options = [o for o in db.transitions(clip, f) if not (o["clip"] == clip and abs(o["frame"] - f) < 10)]
            if options:
                return f, options[0]
    return None


class SEGUE_OT_plan_add(bpy.types.Operator):
    bl_idname = "segue.plan_add"
    bl_label = "Add step"
    bl_description = "Add a step after the last: from the last step's target a little later, to its best transition"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        s = context.scene.segue
        try:
            segue = _segue()
            db = _database(s)
            if s.plan:
                last = s.plan[-1]
                # Best a second after the last step lands, so the plan plays some of it; sooner when
                # the clip ends before that.
                clip, earliest, preferred = last.to_clip, last.to_frame + 1, last.to_frame + int(round(db.clip(last.to_clip).fps))
            else:
                clip, earliest, preferred = (s.start_clip or db.clips[0]), 0, 15
            if clip not in db.clips:
                raise ValueError(f"no clip '{clip}' in the database")
            found = _next_step(db, clip, earliest, preferred)
        except (SetupError, ValueError) as e:  # segue.Error is a ValueError
            return _refused(self, e)
        if found is None:
            self.report({"WARNING"}, f"no transition leaves '{clip}' after frame {earliest - 1 if s.plan else 0}: remove the last step and add again")
            return {"CANCELLED"}
        frame, option = found
        step = s.plan.add()
        step.from_clip, step.from_frame, step.to_clip, step.to_frame = clip, frame, option["clip"], option["frame"]
        s.plan_index = len(s.plan) - 1
        return {"FINISHED"}


class SEGUE_OT_plan_remove(bpy.types.Operator):
    bl_idname = "segue.plan_remove"
    bl_label = "Remove step"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        s = context.scene.segue
        if s.plan:
            s.plan.remove(min(s.plan_index, len(s.plan) - 1))
        return {"FINISHED"}


def _steer_script(text):
    """'TIME DIRECTION SPEED; ...' as segue.synth's steer list of (seconds, degrees, m/s)."""
    out = []
    for k, part in enumerate(p for p in text.split(";") if p.strip()):
        words = part.split()
        try:
            t, d, v = (float(w) for w in words)
        except ValueError:
            raise ValueError(f"steering request {k + 1} '{part.strip()}': expected TIME DIRECTION SPEED (three numbers)") from None
        out.append((t, d, v))
    if not out:
        raise ValueError("the steering script is empty: give requests 'TIME DIRECTION SPEED; ...'")
    return out


class SEGUE_OT_synthesize(bpy.types.Operator):
    bl_idname = "segue.synthesize"
    bl_label = "Synthesize onto armature"
    bl_description = "Synthesize motion from the database, retarget it onto the selected armature and make it the armature's Action"
    bl_options = {"REGISTER", "UNDO"}  # Ctrl-Z takes the Action off again

    @classmethod
    def poll(cls, context):
        return context.active_object is not None and context.active_object.type == "ARMATURE"

    # Long: the options of each mode mapped to segue.synth's keywords, then one synthesis and one
    # Action; each branch a few lines.
    def execute(self, context):
        from . import armature

        s = context.scene.segue
        obj = context.active_object
        try:
            segue = _segue()
            db = _database(s)
            with tempfile.TemporaryDirectory() as d:
                target = os.path.join(d, f"{bpy.path.clean_name(obj.name)}.bvh")
                with open(target, "w") as f:
                    f.write(armature.armature_bvh(obj))
                kw = dict(seed=s.seed, fix_feet=s.fix_feet, half_life=s.half_life, clip=s.start_clip,
                          blend="inertialize" if s.join == "inertialize" else f"frames:{s.in_between}")
                along = s.mode == "path" or (s.mode == "match" and s.match_curve)
                if along:
                    if s.curve is None:
                        raise ValueError("choose a curve object to follow")
                    # The retargeting's root scale, from the first frame of a stored clip on the database's skeleton.
                    _, probe = segue.retarget(db.clip(db.clips[0]).slice(0, 2), target)
                    unit = db.info["parameters"].get("length_unit")
                    if not unit:
                        raise ValueError("the database does not say its length unit: rebuild it")
                    kw.update(mode=s.mode, path=_path_of(context, s, unit, probe["scale"]), seconds=s.seconds if s.seconds > 0 else None)
                    if s.mode == "match":
                        kw.update(path_speed=s.path_speed)
                elif s.mode == "plan":
                    if not s.plan:
                        raise ValueError("add at least one step to the plan")
                    kw.update(mode="plan", seconds=s.seconds if s.seconds > 0 else None, plan=[{"from_clip": p.from_clip, "from_frame": p.from_frame, "to_clip": p.to_clip, "to_frame": p.to_frame} for p in s.plan])
                    kw.pop("clip")
                else:
                    if s.seconds <= 0:
                        raise ValueError(f"{'a random walk' if s.mode == 'random' else 'steering'} needs a length in seconds")
                    kw.update(mode=s.mode, seconds=s.seconds)
                    if s.mode in ("steer", "match"):
                        kw.update(steer=_steer_script(s.steer_script))
                # Onto the armature in one go (segue synth --skeleton), from the database's skeleton.
                moved, report = segue.synth(db, skeleton=target, **kw)
                fps = context.scene.render.fps / context.scene.render.fps_base
                if abs(moved.fps - fps) > 1e-4 * fps:  # a file saying 0.033333 s is 30 fps
                    moved = moved.resample(fps)
            action = armature.write_action(obj, moved, f"segue_{s.mode}_{s.seed}", frame_start=context.scene.frame_start)
            global last_clip
            last_clip = moved
            context.scene.frame_end = context.scene.frame_start + len(moved) - 1
        except (SetupError, ValueError) as e:  # segue.Error is a ValueError: said in the status bar
            return _refused(self, e)
        extra = ""
        if "path" in report:
            extra = f", path RMS {report['path']['rms_m']:.3f} m"
        elif "steering" in report:
            extra = f", heading error {report['steering']['heading_error_deg']:.1f} deg"
        s.status = (f"{action.name}: {len(moved)} frames, {len(report['transitions'])} transitions, discontinuity max {report['discontinuity_max']:.2f}, "
                    f"foot skate {report['foot_skate_mean_cm_per_frame']:.2f} cm/frame" + extra)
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
        elif s.mode in ("steer", "match"):
            if s.mode == "match":
                box.prop(s, "match_curve")
            if s.mode == "match" and s.match_curve:
                box.prop(s, "curve", text="Curve")
                box.prop(s, "path_speed")
            else:
                box.label(text="Steering (time, direction, speed; ...):")
                box.prop(s, "steer_script", text="")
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
