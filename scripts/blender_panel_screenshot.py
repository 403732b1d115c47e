"""Run by scripts/blender-panel-screenshot.sh inside Blender (twice: 'prefs', then 'shot')."""
import sys

import addon_utils
import bpy
import mathutils

args = sys.argv[sys.argv.index("--") + 1:]
if args[0] == "prefs":
    zip_path, python_dir = args[1:]
    bpy.context.preferences.view.show_splash = False
    bpy.ops.preferences.addon_install(filepath=zip_path, overwrite=True)
    addon_utils.enable("segue_motion", default_set=True)
    bpy.context.preferences.addons["segue_motion"].preferences.module_path = python_dir
    bpy.ops.wm.save_userpref()
    raise SystemExit(0)

motions, db_path, out = args[1:]
for o in list(bpy.data.objects):
    bpy.data.objects.remove(o)
import builtins
import io_anim_bvh.import_bvh as bvh  # Blender 3.4's BVH importer opens with mode 'rU' (gone in Python 3.11)

bvh.open = lambda f, mode="r", *a, **k: builtins.open(f, mode.replace("U", ""), *a, **k)
bpy.ops.import_anim.bvh(filepath=motions + "/walk.bvh", global_scale=0.01)
arm = next(o for o in bpy.data.objects if o.type == "ARMATURE")
arm.animation_data.action = None
bpy.context.view_layer.objects.active = arm
scene = bpy.context.scene
scene.render.fps = 30
s = scene.segue
s.motion_folder, s.db_path = motions, db_path
bpy.ops.segue.build_database()
curve = bpy.data.curves.new("path", "CURVE")
curve.dimensions = "3D"
spline = curve.splines.new("BEZIER")
spline.bezier_points.add(3)
for bp, (x, y) in zip(spline.bezier_points, [(0, 0), (0.5, -3), (2.5, -5.5), (3.5, -8.5)]):
    bp.co = (x, y, 0)
    bp.handle_left_type = bp.handle_right_type = "AUTO"
curve_obj = bpy.data.objects.new("path", curve)
scene.collection.objects.link(curve_obj)
s.mode, s.curve, s.seconds, s.fix_feet = "path", curve_obj, 0, True
bpy.ops.segue.synthesize()
scene.frame_set(100)


def arrange():
    # Blender 3.4 has no API to pick the sidebar's tab: for the picture, segue's panel is shown
    # under the tab that is open (Item), above its Transform panel.
    import segue_motion

    panel = segue_motion.SEGUE_PT_panel
    bpy.utils.unregister_class(panel)
    panel.bl_category, panel.bl_order = "Item", -1
    bpy.utils.register_class(panel)
    for area in bpy.context.screen.areas:
        if area.type == "VIEW_3D":
            area.spaces.active.show_region_ui = True
            r3d = area.spaces.active.region_3d
            r3d.view_location = (1.5, -4.5, 0.5)
            r3d.view_rotation = mathutils.Euler((1.05, 0, 0.45)).to_quaternion()
            r3d.view_distance = 10.0
    bpy.app.timers.register(grab, first_interval=1.5)


def grab():
    area = next(a for a in bpy.context.screen.areas if a.type == "VIEW_3D")
    with bpy.context.temp_override(area=area):
        bpy.ops.screen.screenshot_area(filepath=out)
    bpy.ops.wm.quit_blender()


bpy.app.timers.register(arrange, first_interval=2.0)
