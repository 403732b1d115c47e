// Character files (issue 12; figures to read, not a timed test):
//   (1) FBX and glTF load time: segue's read_scene (skeleton, bind pose, animation sampled at its
//       rate, skinned meshes) against Assimp's own import of the same file with the same
//       post-processing (triangulate, join identical vertices, limit bone weights, smooth
//       normals, validate); target: segue adds under 20%. In process (SEGUE_ASSIMP_IN_PROCESS=1)
//       and as by default, with Assimp in a forked child (its crashes on malformed files become
//       errors), which adds the fork and copy-on-write faults.
//   (2) headless rendering of one skinned Geno at 640x360 (target 100 frames/s) and four at
//       1280x720 (the viewer's size; target 60 frames/s), drawn and read back.
// Needs the shared data (../shared/data); skips what is absent.
#include <assimp/scene.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "../src/io/assimp_import.h"
#include "segue/io/load.h"
#include "segue/io/scene.h"
#include "segue/retarget/definition.h"
#include "segue/retarget/joint_map.h"
#include "segue/retarget/retarget.h"
#ifdef SEGUE_BENCH_RENDER
#include "segue/view/offscreen.h"
#endif

using namespace segue;
using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

namespace {
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
template <class F>
double best_of(int n, F f) {
  double best = 1e300;
  for (int i = 0; i < n; ++i) {
    const auto t0 = Clock::now();
    f();
    best = std::min(best, since(t0));
  }
  return best;
}
}  // namespace

int main() {
  const std::string data = SEGUE_SHARED_DATA;
  if (!fs::is_directory(data)) return std::printf("shared data absent (%s): nothing to measure\n", data.c_str()), 0;
  std::printf("(1) load time, best of 5: segue read_scene against Assimp's import alone; target under +20%%\n");
  for (const char* rel : {"characters/geno/Geno.fbx", "exports/blender-3.4/mixamo_Joe_Salsa-Dancing-6.fbx",
                          "exports/blender-3.4/mixamo_Joe_Salsa-Dancing-6.glb", "exports/blender-3.4/cmu_01_01.glb"}) {
    const std::string f = data + "/" + rel;
    if (!fs::exists(f)) continue;
    const double ta = best_of(5, [&] {
      Assimp::Importer imp;
      detail::configure_assimp(imp);  // the reader's own settings and post-processing
      const aiScene* s = imp.ReadFile(f, detail::kAssimpFlags);
      if (!s) std::printf("  assimp failed on %s\n", rel);
    });
    int frames = 0, verts = 0;
    const auto load = [&] {
      auto r = read_scene(f);
      if (!r) return;
      frames = r->clip.num_frames();
      verts = 0;
      for (const auto& m : r->meshes) verts += static_cast<int>(m.positions.size());
    };
    setenv("SEGUE_ASSIMP_IN_PROCESS", "1", 1);
    const double ts = best_of(5, load);
    unsetenv("SEGUE_ASSIMP_IN_PROCESS");
    const double ti = best_of(5, load);  // the default: Assimp in a forked child
    std::printf("  %-52s Assimp %6.1f ms, segue %6.1f ms (%+.0f%%), isolated (default) %6.1f ms; %d frames, %d vertices\n", rel, ta * 1e3, ts * 1e3,
                (ts / ta - 1) * 100, ti * 1e3, frames, verts);
  }
#ifdef SEGUE_BENCH_RENDER
  std::printf("\n(2) skinned Geno walking (a Bandai walk retargeted onto it), drawn and read back\n");
  auto geno = read_scene(data + "/characters/geno/Geno.fbx");
  auto walk = load_motion(data + "/mocap/bandai-namco/dataset-2_walk_normal_001.bvh");
  auto def = find_definition("humanoid");
  if (!geno || !walk || !def) return std::printf("  Geno or the walk is missing\n"), 0;
  auto sm = map_joints(walk->motion.skeleton, &walk->motion.clip, *def);
  auto gm = map_joints(geno->skeleton, &geno->clip, *def);
  if (!sm || !gm) return 1;
  auto r = retarget(walk->motion.skeleton, walk->motion.clip, geno->skeleton, plan_between(*def, *sm, geno->skeleton, *gm));
  if (!r) return 1;
  std::size_t verts = 0;
  for (const auto& m : geno->meshes) verts += m.positions.size();
  for (const auto& [n, w, h, target] : {std::tuple{1, 640, 360, 100}, std::tuple{4, 1280, 720, 60}}) {
    std::vector<Character> cs;
    for (int i = 0; i < n; ++i) cs.push_back(Character::make("geno", r->skeleton, r->clip, character_color(i), geno->meshes));
    arrange_side_by_side(cs);
    auto off = OffscreenRenderer::create(w, h);
    if (!off) return std::fprintf(stderr, "%s\n", off.error().to_string().c_str()), 1;
    Camera cam = initial_camera(cs, CameraMode::Track, 0, static_cast<double>(w) / h);
    Image im;
    const int frames = 200;
    double t = 0;
    for (int k = -10; k < frames; ++k) {
      std::vector<int> f(static_cast<std::size_t>(n), std::max(0, k) % r->clip.num_frames());
      const auto t0 = Clock::now();
      off.value()->render(build_draw_list(cs, f, {}), cam, im);
      if (k >= 0) t += since(t0);
    }
    std::printf("  %d Geno%s (%zu vertices each) at %dx%d: %.1f ms a frame, %.0f frames/s (target %d)\n", n, n > 1 ? "s" : " ", verts, w, h, t / frames * 1e3,
                frames / t, target);
    // Where the time goes: without shadows (one skinning pass fewer) and without the read-back.
    RenderStyle no_shadow;
    no_shadow.shadow_on = false;
    double t2 = 0;
    for (int k = 0; k < frames; ++k) {
      std::vector<int> f(static_cast<std::size_t>(n), k % r->clip.num_frames());
      const auto t0 = Clock::now();
      off.value()->render(build_draw_list(cs, f, {}), cam, im, no_shadow);
      t2 += since(t0);
    }
    double tl = 0;
    for (int k = 0; k < frames; ++k) {
      std::vector<int> f(static_cast<std::size_t>(n), k % r->clip.num_frames());
      const auto t0 = Clock::now();
      (void)build_draw_list(cs, f, {});
      tl += since(t0);
    }
    std::printf("    without shadows %.1f ms a frame; building the draw list (FK, palettes) %.2f ms\n", t2 / frames * 1e3, tl / frames * 1e3);
  }
#endif
  return 0;
}
