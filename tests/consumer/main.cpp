// Uses the installed library as a downstream project would: generate a sample walk, write it as
// BVH, read it back, and check forward kinematics agree.
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "segue/clip/fk.h"
#include "segue/io/bvh.h"
#include "segue/io/load.h"
#include "segue/sample/locomotion.h"

int main(int argc, char** argv) {
  using namespace segue;
  if (argc != 2) return 1;
  std::filesystem::create_directories(argv[1]);
  const std::string path = std::string(argv[1]) + "/walk.bvh";
  const Skeleton s = sample_humanoid();
  const Clip c = generate_locomotion(s, builtin_sample_specs().front(), 30);
  if (auto st = save_bvh(bvh_from_motion(s, c), path); !st) return std::fprintf(stderr, "%s\n", st.error().to_string().c_str()), 1;
  auto back = load_motion(path);
  if (!back) return std::fprintf(stderr, "%s\n", back.error().to_string().c_str()), 1;
  double worst = 0;
  for (int f = 0; f < c.num_frames(); f += 10) {
    const auto a = fk_positions(s, c, f), b = fk_positions(back->motion.skeleton, back->motion.clip, f);
    for (std::size_t j = 0; j < a.size(); ++j) worst = std::max(worst, length(a[j] - b[j]));
  }
  std::printf("consumer: %d joints, %d frames, round trip through BVH within %.2g length units\n", back->motion.skeleton.num_joints(),
              back->motion.clip.num_frames(), worst);
  return worst < 1e-3 ? 0 : 1;
}
