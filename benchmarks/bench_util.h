#pragma once
// What the benchmarks share: wall time, percentiles, the shared Bandai Namco set.
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

namespace segue::bench {

using Clock = std::chrono::steady_clock;
inline double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// The q-quantile (0..1) of v, nearest rank; 0 for none.
inline double pct(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[q * static_cast<double>(v.size() - 1)];
}

// The Bandai Namco locomotion of dataset 2 (86 clips) under `mocap_dir`, sorted; empty when absent.
inline std::vector<std::string> bandai_dataset2(const std::string& mocap_dir) {
  std::vector<std::string> files;
  const std::filesystem::path dir = std::filesystem::path(mocap_dir) / "bandai-namco";
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return files;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().filename().string().rfind("dataset-2_", 0) == 0) files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace segue::bench
