// Rendering speed under Mesa's software renderer (llvmpipe; not a timed test: figures to read).
//   (1) the viewer's scene (grid, shadows, solid capsules, trajectories) at 1280x720 with 1 and
//       with 10 characters: wall time per frame including draw-list building and glFinish
//       (target: 60 frames/s, 16.7 ms, with 10);
//   (2) headless `segue render` throughput at 640x360: frames per second drawn and read back
//       (target 100), and with PNG encoding;
//   (3) steering latency: from a changed request to the avatar's response, in frames of motion
//       (the first frame whose travel direction has turned 10 degrees toward the request) and in
//       wall time of the steps in between.
// Characters are the built-in sample motions (21 joints) side by side.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "segue/database/database.h"
#include "segue/io/bvh.h"
#include "segue/io/motion.h"
#include "segue/sample/locomotion.h"
#include "segue/synth/steering.h"
#include "segue/view/offscreen.h"

using namespace segue;
using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

namespace {
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
}  // namespace

int main() {
  const Skeleton s = sample_humanoid();
  const auto specs = builtin_sample_specs();
  std::vector<Character> ten;
  for (int i = 0; i < 10; ++i)
    ten.push_back(Character::make("c" + std::to_string(i), s, generate_locomotion(s, specs[static_cast<std::size_t>(i) % specs.size()], 30)));
  arrange_side_by_side(ten);
  std::printf("(1) the viewer's scene at 1280x720 (solid, shadows, grid, trajectories); target 60 frames/s with 10 characters\n");
  {
    auto off = OffscreenRenderer::create(1280, 720);
    if (!off) return std::fprintf(stderr, "%s\n", off.error().to_string().c_str()), 1;
    Image im;
    for (int n : {1, 10}) {
      std::vector<Character> cs(ten.begin(), ten.begin() + n);
      Camera cam = initial_camera(cs, CameraMode::Fixed, 0);
      const int frames = 120;
      double draw = 0;
      for (int k = -10; k < frames; ++k) {  // 10 warm-up frames
        std::vector<int> f(static_cast<std::size_t>(n), std::max(0, k) % 200);
        const auto t0 = Clock::now();
        off.value()->render(build_draw_list(cs, f, {}), cam, im);  // includes glFinish and the read-back
        if (k >= 0) draw += since(t0);
      }
      std::printf("  %2d character%s: %.2f ms a frame (%.0f frames/s), read-back included\n", n, n == 1 ? " " : "s", draw / frames * 1e3, frames / draw);
    }
  }
  std::printf("\n(2) headless rendering at 640x360, one character, track camera; target 100 frames/s\n");
  {
    auto off = OffscreenRenderer::create(640, 360);
    if (!off) return std::fprintf(stderr, "%s\n", off.error().to_string().c_str()), 1;
    std::vector<Character> one(ten.begin(), ten.begin() + 1);
    Camera cam = initial_camera(one, CameraMode::Track, 0);
    Image im;
    const int frames = 240;
    auto t0 = Clock::now();
    for (int k = 0; k < frames; ++k) {
      cam.follow(joint_positions(one[0], k).front());
      off.value()->render(build_draw_list(one, {k}, {}), cam, im);
    }
    const double t = since(t0);
    const std::string png = (fs::temp_directory_path() / "segue_bench_render.png").string();
    t0 = Clock::now();
    for (int k = 0; k < 30; ++k)
      if (!write_png(png, im).ok()) return 1;
    const double t_png = since(t0) / 30;
    std::printf("  %.0f frames/s drawn and read back (%.2f ms a frame); PNG encoding adds %.1f ms a frame (%.0f frames/s with PNG files)\n", frames / t,
                t / frames * 1e3, t_png * 1e3, 1 / (t / frames + t_png));
  }
  std::printf("\n(3) steering latency on the sample database\n");
  {
    const fs::path dir = fs::temp_directory_path() / "segue_bench_render_db";
    fs::create_directories(dir);
    std::vector<std::string> files;
    for (const auto& spec : specs) {
      const std::string p = (dir / (spec.name + ".bvh")).string();
      if (!save_bvh(bvh_from_motion(s, generate_locomotion(s, spec, 30)), p).ok()) return 1;
      files.push_back(p);
    }
    const std::string dbp = (dir / "m.db").string();
    if (!build_database(dbp, files)) return 1;
    auto db = load_database(dbp);
    if (!db) return 1;
    SteerOptions so;
    so.clip = "walk";
    std::vector<int> latency;
    double step_wall = 0;
    int steps = 0;
    for (int trial = 0; trial < 12; ++trial) {
      auto st = Steering::create(*db, so);
      if (!st) return 1;
      for (int k = 0; k < 60 + trial * 7; ++k) st->step({0, 1.3});  // walking along +Z
      const double want = (trial % 2 ? 1 : -1) * kPi / 2;
      std::vector<Vec3> root;
      int responded = -1;
      for (int k = 0; k < 90 && responded < 0; ++k) {
        const auto t0 = Clock::now();
        st->step({want, 1.3});
        step_wall += since(t0);
        ++steps;
        root.push_back(st->stream().translations()[0]);
        if (root.size() > 6) {
          const Vec3 d = root.back() - root[root.size() - 7];
          if (std::fabs(std::remainder(std::atan2(d.x, d.z), 2 * kPi)) > 10 * kPi / 180 && std::atan2(d.x, d.z) * want > 0) responded = k + 1;
        }
      }
      latency.push_back(responded < 0 ? 90 : responded);
    }
    std::sort(latency.begin(), latency.end());
    std::printf(
        "  a 90-degree request turns the travel direction 10 degrees toward it after %d frames median (%.0f ms of motion at 30 fps), %d worst; a step takes "
        "%.1f us\n",
        latency[latency.size() / 2], latency[latency.size() / 2] * 1000.0 / 30, latency.back(), step_wall / steps * 1e6);
  }
  return 0;
}
