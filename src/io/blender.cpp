#include "segue/io/blender.h"

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include "segue/io/bvh.h"
#include "segue/base/file.h"
#include "segue/io/motion.h"

extern char** environ;

namespace segue {

namespace {

// Imports argv[-3] (BVH), saves argv[-1]; argv[-2] is the frame rate.
constexpr const char* kScript = R"PY(
import bpy, builtins, sys
import io_anim_bvh.import_bvh as importer
# Blender 3.4 on Python 3.11: the importer opens with mode 'rU', which 3.11 removed.
importer.open = lambda f, mode='r', *a, **k: builtins.open(f, mode.replace('U', ''), *a, **k)
bvh, fps, out = sys.argv[sys.argv.index('--') + 1:]
bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene
scene.render.fps = max(1, round(float(fps)))
scene.render.fps_base = scene.render.fps / float(fps)
r = bpy.ops.import_anim.bvh(filepath=bvh, frame_start=1, use_fps_scale=False, update_scene_fps=False, update_scene_duration=True, rotate_mode='NATIVE')
assert r == {'FINISHED'}, r
bpy.ops.wm.save_as_mainfile(filepath=out, compress=True)
print('segue: saved', out)
)PY";

// Imports argv[-3] (glTF binary with the body); argv[-2] is the frame rate. argv[-1] ending in
// .fbx: exported as binary FBX by Blender's exporter, not Assimp's (Debian 12's Assimp 5.2.5
// writes binary FBX that no reader takes back, assimp#4686: "block offset is out of range" on
// its own output, and its ASCII FBX is refused by Blender's importer); else saved as a scene.
constexpr const char* kGltfScript = R"PY(
import bpy, sys
import numpy
# Blender 3.4's glTF importer uses numpy.bool (skinned meshes), which NumPy 1.24 (Debian 12) removed.
if not hasattr(numpy, 'bool'): numpy.bool = bool
glb, fps, out = sys.argv[sys.argv.index('--') + 1:]
fbx = out.endswith('.fbx')
bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene
scene.render.fps = max(1, round(float(fps)))
scene.render.fps_base = scene.render.fps / float(fps)
r = bpy.ops.import_scene.gltf(filepath=glb)
assert r == {'FINISHED'}, r
if not fbx:
    # Keys on frames 1..N, as the BVH path writes them (the importer starts at frame 0).
    for act in bpy.data.actions:
        for fc in act.fcurves:
            for kp in fc.keyframe_points:
                kp.co.x += 1
                kp.handle_left.x += 1
                kp.handle_right.x += 1
acts = list(bpy.data.actions)
if acts:
    lo, hi = acts[0].frame_range
    scene.frame_start, scene.frame_end = int(round(lo)), int(round(hi))
if fbx:
    # Every frame keyed as it is (no simplification), no leaf bones added, Y up and -Z forward as
    # engines and Blender's own importer expect; textures embedded so the file travels alone.
    r = bpy.ops.export_scene.fbx(filepath=out, object_types={'ARMATURE', 'MESH'}, add_leaf_bones=False, bake_anim=True, bake_anim_use_all_actions=False,
                                 bake_anim_use_nla_strips=False, bake_anim_force_startend_keying=True, bake_anim_simplify_factor=0.0,
                                 apply_unit_scale=True, axis_forward='-Z', axis_up='Y', path_mode='COPY', embed_textures=True)
    assert r == {'FINISHED'}, r
else:
    bpy.ops.wm.save_as_mainfile(filepath=out, compress=True)
print('segue: saved', out)
)PY";

std::string tail_of(const std::string& path, std::size_t bytes) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string s = ss.str();
  return s.size() > bytes ? "..." + s.substr(s.size() - bytes) : s;
}

// Runs argv with stdout and stderr into `log`; the exit status, or an error on spawn failure or timeout.
Result<int> run(const std::vector<std::string>& args, const std::string& log, double timeout) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  pid_t pid = 0;
  const int e = posix_spawnp(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (e != 0) return Error("cannot start '" + args[0] + "': " + std::strerror(e) + " (is Blender installed? --blender PATH)");
  const auto t0 = std::chrono::steady_clock::now();
  for (;;) {
    int status = 0;
    const pid_t w = waitpid(pid, &status, WNOHANG);
    if (w == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
    if (w < 0) return Error("waiting for Blender failed");
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > timeout) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      return Error("Blender did not finish within " + std::to_string(static_cast<int>(timeout)) + " s");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

}  // namespace

namespace {
// Runs `script` on `input` with Blender and moves its saved scene onto `path`.
Status run_blender_save(const char* script, const std::string& input, double fps_value, const std::string& base, const std::string& path,
                        const BlenderOptions& o, const char* extension = ".blend") {
  const std::string py = base + ".py", log = base + ".log", out = base + extension;
  struct Cleanup {
    std::vector<std::string> files;
    ~Cleanup() {
      std::error_code ec;
      for (const auto& f : files) std::filesystem::remove(f, ec);
    }
  } cleanup{{py, log, out, out + "1"}};
  if (auto s = write_file_atomic(py, script); !s) return s;
  char fps[32];
  std::snprintf(fps, sizeof fps, "%.9g", fps_value);
  auto rc = run({o.executable, "-b", "--factory-startup", "--python-exit-code", "1", "--python", py, "--", input, fps, out}, log, o.timeout_seconds);
  if (!rc) return Error(path + ": " + rc.error().message);
  std::error_code ec;
  if (*rc != 0 || !std::filesystem::exists(out, ec)) return Error(path + ": Blender failed (exit " + std::to_string(*rc) + "): " + tail_of(log, 600));
  auto target = resolve_output(path);  // through the user's own links, as every output
  if (!target) return target.error();
  return replace_file(out, *target, path);
}
}  // namespace

Status save_blend(const Skeleton& skeleton, const Clip& clip, const std::string& path, const BlenderOptions& o) {
  if (clip.num_frames() < 1) return Error(path + ": no frames to save");
  // Blender wants absolute paths.
  const std::string base = std::filesystem::absolute(path).string() + ".tmp" + std::to_string(::getpid());
  const std::string bvh = base + ".bvh";
  struct Cleanup {
    std::string f;
    ~Cleanup() {
      std::error_code ec;
      std::filesystem::remove(f, ec);
    }
  } cleanup{bvh};
  if (auto s = save_bvh(bvh_from_motion(skeleton, clip), bvh); !s) return s;
  return run_blender_save(kScript, bvh, 1.0 / clip.frame_time(), base, path, o);
}

Status save_blend_from_gltf(const std::string& glb_path, double fps, const std::string& path, const BlenderOptions& o) {
  const std::string base = std::filesystem::absolute(path).string() + ".tmp" + std::to_string(::getpid());
  return run_blender_save(kGltfScript, std::filesystem::absolute(glb_path).string(), fps, base, path, o);
}

Status save_fbx_from_gltf(const std::string& glb_path, double fps, const std::string& path, const BlenderOptions& o) {
  const std::string base = std::filesystem::absolute(path).string() + ".tmp" + std::to_string(::getpid());
  return run_blender_save(kGltfScript, std::filesystem::absolute(glb_path).string(), fps, base, path, o, ".fbx");
}

Status open_in_blender(const std::string& blend_path, const BlenderOptions& o) {
  std::vector<std::string> args{o.executable, blend_path};
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int e = posix_spawnp(&pid, argv[0], nullptr, nullptr, argv.data(), environ);
  if (e != 0) return Error("cannot start '" + o.executable + "': " + std::strerror(e));
  return Ok{};
}

}  // namespace segue
