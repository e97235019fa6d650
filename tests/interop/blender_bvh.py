# Imports a BVH with Blender's own importer (headless) and checks it against expectations.
# Usage: blender -b --factory-startup --python-exit-code 1 --python blender_bvh.py -- \
#          FILE.bvh EXPECTED.json
# EXPECTED.json: {"frames": N, "joints": [...], "tolerance": T,
#                 "positions": [{"frame": F (0-based), "joint": NAME, "xyz": [x, y, z]}, ...],
#                 "directions": [{"frame": F, "joint": NAME, "dir": [x, y, z]}, ...],
#                 "direction_tolerance_rad": A}
# (positions and directions in the take's Z-up coordinates and units; a direction is the pose
# bone's head-to-tail vector, checked by its angle; "positions" and "directions" are optional). Prints one line per check; exits 1 on
# the first failure (an exception, with --python-exit-code 1).
import builtins
import json
import sys

import bpy

# Debian's Blender 3.4.1 BVH importer opens the file with mode 'rU', which Python 3.11 rejects
# (ValueError: invalid mode: 'rU'): drop the 'U'.
_open = builtins.open


def _open_without_u(file, mode="r", *args, **kwargs):
    if isinstance(mode, str) and "U" in mode:
        mode = mode.replace("U", "") or "r"
    return _open(file, mode, *args, **kwargs)


builtins.open = _open_without_u

argv = sys.argv[sys.argv.index("--") + 1:]
bvh_path, expected_path = argv[0], argv[1]
with _open(expected_path) as f:
    expected = json.load(f)

bpy.ops.wm.read_factory_settings(use_empty=True)
result = bpy.ops.import_anim.bvh(filepath=bvh_path, update_scene_fps=True,
                                 update_scene_duration=True, global_scale=1.0)
assert result == {"FINISHED"}, f"import failed: {result}"
armatures = [o for o in bpy.context.scene.objects if o.type == "ARMATURE"]
assert len(armatures) == 1, f"expected one armature, got {len(armatures)}"
arm = armatures[0]
scene = bpy.context.scene

# The frame count is the number of keys of the animation (Blender 3.4 sets the scene's end one
# frame past the last key, so the scene range is not used).
action = arm.animation_data.action
keys = {len(fc.keyframe_points) for fc in action.fcurves}
assert len(keys) == 1, f"fcurves with different key counts: {keys}"
frames = keys.pop()
print(f"blender: frames {frames} (scene {scene.frame_start}..{scene.frame_end}), "
      f"fps {scene.render.fps / scene.render.fps_base:.3f}")
assert frames == expected["frames"], f"frame count {frames}, expected {expected['frames']}"

names = [b.name for b in arm.data.bones]
print(f"blender: {len(names)} bones")
assert names == expected["joints"], f"bones {names}, expected {expected['joints']}"

worst = 0.0
for p in expected.get("positions", []):
    scene.frame_set(scene.frame_start + p["frame"])
    bone = arm.pose.bones[p["joint"]]
    head = arm.matrix_world @ bone.head
    err = max(abs(head[i] - p["xyz"][i]) for i in range(3))
    worst = max(worst, err)
    assert err <= expected["tolerance"], (
        f"frame {p['frame']} {p['joint']}: blender {tuple(head)}, expected {p['xyz']}")
print(f"blender: {len(expected.get('positions', []))} positions match, worst error {worst:.6f}")
worst_rad = 0.0
for d in expected.get("directions", []):
    scene.frame_set(scene.frame_start + d["frame"])
    bone = arm.pose.bones[d["joint"]]
    along = (arm.matrix_world @ bone.tail) - (arm.matrix_world @ bone.head)
    want = type(along)(d["dir"])
    angle = along.angle(want)
    worst_rad = max(worst_rad, angle)
    assert angle <= expected["direction_tolerance_rad"], (
        f"frame {d['frame']} {d['joint']}: blender direction {tuple(along)}, expected {d['dir']}")
if "directions" in expected:
    print(f"blender: {len(expected['directions'])} bone directions match, "
          f"worst {worst_rad:.6f} rad")
if "fps" in expected:
    fps = scene.render.fps / scene.render.fps_base
    assert abs(fps - expected["fps"]) < 0.01, f"fps {fps}, expected {expected['fps']}"
print("blender: OK")
