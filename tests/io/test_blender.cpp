// io/blender.h: the invalid setups first. A Blender that cannot be run is an error naming it, and
// the file aimed at is left as it was (the real import is tests/blend_blender.sh, under ctest).
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "segue/io/blender.h"
#include "segue/sample/locomotion.h"
#include "test_util.h"

using namespace segue;

TEST(Blender, AMissingExecutableIsAnErrorAndTheOldFileStays) {
  const std::string path = test::temp_path("kept.blend");
  std::ofstream(path) << "old contents";
  const Skeleton s = sample_humanoid();
  const Clip c = generate_locomotion(s, builtin_sample_specs().front(), 30);
  BlenderOptions o;
  o.executable = test::temp_path("no-such-blender");
  const Status st = save_blend(s, c, path, o);
  ASSERT_FALSE(st.ok());
  EXPECT_FALSE(st.error().to_string().empty());
  std::ifstream in(path);
  std::stringstream got;
  got << in.rdbuf();
  EXPECT_EQ(got.str(), "old contents");
}
