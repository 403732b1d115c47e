#pragma once
// Helpers shared by the tests: fixture paths, the shared data folder, quaternion comparison.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <optional>

#include <filesystem>
#include <string>
#include <system_error>

#include <unistd.h>
#include <vector>

#include "segue/io/bvh.h"
#include "segue/io/motion.h"
#include "segue/math/quat.h"
#include "segue/sample/locomotion.h"

namespace segue::test {

inline std::string fixture(const std::string& rel) { return std::string(SEGUE_FIXTURES) + "/" + rel; }

// The shared real-data folder, or empty when it is absent (tests then GTEST_SKIP()).
inline std::string shared_data() {
  std::error_code ec;
  return std::filesystem::is_directory(SEGUE_SHARED_DATA, ec) ? std::string(SEGUE_SHARED_DATA) : std::string();
}

inline std::vector<std::string> shared_files(const std::string& ext, bool include_malformed = false) {
  std::vector<std::string> out;
  const std::string root = shared_data();
  if (root.empty()) return out;
  for (const auto& e : std::filesystem::recursive_directory_iterator(root)) {
    if (!e.is_regular_file() || e.path().extension() != ext) continue;
    const bool bad = e.path().string().find("/malformed/") != std::string::npos;
    if (bad == include_malformed) out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

// The Bandai Namco locomotion of dataset 2 (86 clips: walks, runs, turning walks), sorted; empty
// when the shared data is absent.
inline std::vector<std::string> bandai_dataset2() {
  std::vector<std::string> files;
  const std::string root = shared_data();
  if (root.empty()) return files;
  for (const auto& e : std::filesystem::directory_iterator(root + "/bandai-namco"))
    if (e.path().filename().string().rfind("dataset-2_", 0) == 0) files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  return files;
}

// A path inside this test process's own scratch folder, `TempDir()/segue_<pid>/name`. ctest runs
// each test case as its own process, two at a time, so fixed names under TempDir() would race
// (one case deleting the folder another is building in). The folder is removed at exit.
inline std::string temp_path(const std::string& name) {
  struct Scratch {
    std::string dir;
    Scratch() : dir(::testing::TempDir() + "/segue_" + std::to_string(::getpid())) { std::filesystem::create_directories(dir); }
    ~Scratch() {
      std::error_code ec;
      std::filesystem::remove_all(dir, ec);
    }
  };
  static const Scratch scratch;
  return scratch.dir + "/" + name;
}

// A fresh folder `temp_path(name)` holding the built-in sample motions as BVH at 30 fps.
inline std::string write_sample_clips(const std::string& name) {
  const std::string d = temp_path(name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  const Skeleton s = sample_humanoid();
  for (const auto& spec : builtin_sample_specs())
    if (!save_bvh(bvh_from_motion(s, generate_locomotion(s, spec, 30)), d + "/" + spec.name + ".bvh").ok()) std::abort();
  return d;
}

// Angle (radians) between two rotations, q and -q equal.
inline double rot_diff(const Quat& a, const Quat& b) { return quat_angle_between(a, b); }

}  // namespace segue::test
