"""An armature as segue sees it, and segue's clips as the armature's Actions.

Spaces. segue works Y up, rest frames aligned with the world, lengths in the file's unit
(docs/conventions.md); Blender is Z up. The rotation C (+90 degrees about X) takes segue's axes to
Blender's: (x, y, z) -> (x, -z, y), so a character facing segue's +Z faces Blender's -Y.

An armature goes to segue as a BVH (its rest pose: every bone a joint at its world-space head, in
metres, end sites at the leaf bones' tails, one frame of zero rotations). A clip retargeted onto
that BVH comes back with local rotations L_j (segue's, parent-relative, rest frames world-aligned);
a bone whose world rest orientation is R_j gets the pose-space rotation R_j^-1 (C L_j C^-1) R_j, and
the root bone the location that puts its head where the clip's root is.
"""
import math

import numpy as np

C = np.array([math.cos(math.pi / 4), math.sin(math.pi / 4), 0.0, 0.0])  # w x y z: +90 degrees about X


def qmul(a, b):
    """Hamilton products of quaternion arrays (... x 4, w x y z)."""
    aw, ax, ay, az = np.moveaxis(a, -1, 0)
    bw, bx, by, bz = np.moveaxis(b, -1, 0)
    return np.stack([aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw], axis=-1)


def qconj(q):
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def to_segue(v):
    """Blender world (x, y, z) -> segue (x, z, -y)."""
    v = np.asarray(v, dtype=float)
    return np.stack([v[..., 0], v[..., 2], -v[..., 1]], axis=-1)


def to_blender(v):
    """segue (x, y, z) -> Blender world (x, -z, y)."""
    v = np.asarray(v, dtype=float)
    return np.stack([v[..., 0], -v[..., 2], v[..., 1]], axis=-1)


def armature_bvh(obj):
    """The armature object's rest pose as BVH text (world space, metres, segue's axes)."""
    mw = obj.matrix_world
    bones = list(obj.data.bones)  # parents before children
    heads = {b.name: to_segue(np.array(mw @ b.head_local)) for b in bones}
    tails = {b.name: to_segue(np.array(mw @ b.tail_local)) for b in bones}
    lines = ["HIERARCHY"]

    def emit(b, depth):
        pad = "  " * depth
        off = heads[b.name] - (heads[b.parent.name] if b.parent else 0.0)
        if b.parent is None:
            lines.append(f"{pad}ROOT {b.name}")
        else:
            lines.append(f"{pad}JOINT {b.name}")
        lines.append(pad + "{")
        lines.append(f"{pad}  OFFSET {off[0]:.6f} {off[1]:.6f} {off[2]:.6f}")
        if b.parent is None:
            lines.append(f"{pad}  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation")
        else:
            lines.append(f"{pad}  CHANNELS 3 Zrotation Xrotation Yrotation")
        if b.children:
            for c in b.children:
                emit(c, depth + 1)
        else:
            e = tails[b.name] - heads[b.name]
            lines.append(f"{pad}  End Site")
            lines.append(pad + "  {")
            lines.append(f"{pad}    OFFSET {e[0]:.6f} {e[1]:.6f} {e[2]:.6f}")
            lines.append(pad + "  }")
        lines.append(pad + "}")

    roots = [b for b in bones if b.parent is None]
    if len(roots) != 1:
        raise ValueError(f"armature '{obj.name}' has {len(roots)} root bones; segue needs one")
    emit(roots[0], 0)
    count = 3 + 3 * len(bones)
    root = heads[roots[0].name]
    frame = [f"{root[0]:.6f}", f"{root[1]:.6f}", f"{root[2]:.6f}"] + ["0"] * (count - 3)
    lines += ["MOTION", "Frames: 1", "Frame Time: 0.0333333", " ".join(frame)]
    return "\n".join(lines) + "\n"


def rest_rotation(obj, bone):
    """World rest orientation of a bone as a quaternion (w x y z), scale removed."""
    m = (obj.matrix_world @ bone.matrix_local).to_3x3().normalized()
    q = m.to_quaternion()
    return np.array([q.w, q.x, q.y, q.z])


def write_action(obj, clip, name, frame_start=1):
    """Keys the clip (retargeted onto armature_bvh(obj)) as a new Action on the armature: every bone's
    rotation_quaternion and the root bone's location, one key per frame. The Action keeps a fake
    user, so earlier ones survive saving. Returns the Action."""
    import bpy

    bones = {b.name: b for b in obj.data.bones}
    names = clip.skeleton.names
    missing = [n for n in names if n not in bones]
    if missing:
        raise ValueError(f"the clip's joints {missing[:5]} are not bones of '{obj.name}'")
    F = len(clip)
    L = np.array(clip.rotations)  # frames x joints x 4, segue's axes
    Lw = qmul(qmul(C, L), qconj(C))  # the same rotations in Blender's axes
    action = bpy.data.actions.new(name)
    # Kept when the armature moves on to the next synthesis: an Action nobody uses is dropped when
    # the .blend is saved, unless it has a fake user.
    action.use_fake_user = True
    if obj.animation_data is None:
        obj.animation_data_create()
    obj.animation_data.action = action
    frames = np.arange(F, dtype=float) + frame_start

    def keys(path, index, values, group):
        fc = action.fcurves.new(path, index=index, action_group=group)
        fc.keyframe_points.add(F)
        co = np.empty(2 * F)
        co[0::2], co[1::2] = frames, values
        fc.keyframe_points.foreach_set("co", co)
        fc.keyframe_points.foreach_set("interpolation", [2] * F)  # LINEAR: one key per frame already
        fc.update()

    for j, n in enumerate(names):
        R = rest_rotation(obj, bones[n])
        B = qmul(qmul(qconj(R), Lw[:, j]), R)
        # One hemisphere frame to frame, so interpolation never takes the long way round: each
        # frame's sign flips with the product of the sign changes before it.
        if F > 1:
            turn = np.where(np.einsum("ij,ij->i", B[1:], B[:-1]) < 0, -1.0, 1.0)
            B[1:] *= np.cumprod(turn)[:, None]
        pb = obj.pose.bones[n]
        pb.rotation_mode = "QUATERNION"
        for i in range(4):
            keys(f'pose.bones["{n}"].rotation_quaternion', i, B[:, i], n)
    # The root: where the clip's root is (metres, world), as a location in its rest space.
    root = bones[names[0]]
    p_world = to_blender(np.array(clip.root_positions))
    to_rest = np.array(root.matrix_local.inverted() @ obj.matrix_world.inverted())  # world point -> the root bone's rest space
    loc = p_world @ to_rest[:3, :3].T + to_rest[:3, 3]
    for i in range(3):
        keys(f'pose.bones["{names[0]}"].location', i, loc[:, i], names[0])
    return action
