// BVH parse throughput and peak memory, with Assimp's import of the same files as the baseline,
// measured in the same run.
//
// Method:
//  - Files: the largest BVH under ../shared/data/mocap (if present) and a generated file of
//    30 joints x 100,000 frames (random walk angles, "%.6f", written once to the temp folder).
//    Both are read through the OS page cache (warm after the first iteration).
//  - segue/parse: read_bvh (mmap + parse into the document); segue/load: load_motion (parse +
//    conversion to quaternion clip); assimp/import: aiImportFile(path, 0), no post-processing.
//    Throughput = file bytes / wall time per iteration. The summary prints MB/s and the ratio
//    segue/assimp for each file.
//  - Peak memory: the benchmark re-runs itself as a fresh process per file (`--peak FILE`), loads
//    the file to a clip and reports getrusage's maxrss minus the RSS before loading, next to the
//    decoded clip's size (frames x joints x (quaternion + translation) doubles).
#include <assimp/cimport.h>
#include <assimp/scene.h>
#include <benchmark/benchmark.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>

#include "segue/io/bvh.h"
#include "segue/io/load.h"

namespace fs = std::filesystem;

namespace {

std::string generated_file() {
  const fs::path p = fs::temp_directory_path() / "segue_bench_30x100000.bvh";
  if (fs::exists(p) && fs::file_size(p) > 1000000) return p.string();
  std::string t = "HIERARCHY\nROOT J0\n{\n\tOFFSET 0 0 0\n\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n";
  for (int j = 1; j < 30; ++j) t += "JOINT J" + std::to_string(j) + "\n{\n\tOFFSET 0 10 0\n\tCHANNELS 3 Zrotation Xrotation Yrotation\n";
  t += "End Site\n{\n\tOFFSET 0 5 0\n}\n";
  for (int j = 0; j < 30; ++j) t += "}\n";
  const int frames = 100000, channels = 93;
  t += "MOTION\nFrames: " + std::to_string(frames) + "\nFrame Time: 0.0083333\n";
  std::mt19937_64 rng(1);
  std::normal_distribution<double> step(0, 0.8);
  std::vector<double> v(channels, 0.0);
  char buf[32];
  for (int f = 0; f < frames; ++f) {
    for (int c = 0; c < channels; ++c) {
      v[c] += step(rng);
      std::snprintf(buf, sizeof buf, c ? " %.6f" : "%.6f", v[c]);
      t += buf;
    }
    t += '\n';
  }
  std::ofstream(p, std::ios::binary) << t;
  return p.string();
}

std::string largest_shared() {
  std::error_code ec;
  std::string best;
  std::uintmax_t size = 0;
  if (!fs::is_directory(SEGUE_SHARED_DATA, ec)) return best;
  for (const auto& e : fs::recursive_directory_iterator(SEGUE_SHARED_DATA)) {
    if (e.path().extension() != ".bvh" || e.path().string().find("/malformed/") != std::string::npos) continue;
    if (e.file_size() > size) {
      size = e.file_size();
      best = e.path().string();
    }
  }
  return best;
}

void bm_segue_parse(benchmark::State& st, const std::string& path) {
  for (auto _ : st) {
    auto d = segue::read_bvh(path);
    if (!d) st.SkipWithError(d.error().to_string().c_str());
    benchmark::DoNotOptimize(d);
  }
  st.SetBytesProcessed(static_cast<std::int64_t>(st.iterations()) * static_cast<std::int64_t>(fs::file_size(path)));
}

void bm_segue_load(benchmark::State& st, const std::string& path) {
  for (auto _ : st) {
    auto m = segue::load_motion(path);
    if (!m) st.SkipWithError(m.error().to_string().c_str());
    benchmark::DoNotOptimize(m);
  }
  st.SetBytesProcessed(static_cast<std::int64_t>(st.iterations()) * static_cast<std::int64_t>(fs::file_size(path)));
}

void bm_assimp(benchmark::State& st, const std::string& path) {
  for (auto _ : st) {
    const aiScene* s = aiImportFile(path.c_str(), 0);
    if (!s) st.SkipWithError(aiGetErrorString());
    benchmark::DoNotOptimize(s);
    aiReleaseImport(s);
  }
  st.SetBytesProcessed(static_cast<std::int64_t>(st.iterations()) * static_cast<std::int64_t>(fs::file_size(path)));
}

// Collects seconds per iteration by benchmark name for the ratio summary.
class Collect : public benchmark::ConsoleReporter {
 public:
  std::map<std::string, double> seconds;
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs)
      if (!r.error_occurred && r.iterations > 0) {
        std::string name = r.benchmark_name();
        name = name.substr(0, name.find("/min_time"));
        seconds[name] = r.GetAdjustedRealTime() / 1e3;  // ms -> s
      }
    ConsoleReporter::ReportRuns(runs);
  }
};

long rss_kb() {
  std::ifstream in("/proc/self/statm");
  long pages = 0, resident = 0;
  in >> pages >> resident;
  return resident * (sysconf(_SC_PAGESIZE) / 1024);
}

int peak_child(const char* path) {
  const long before = rss_kb();
  auto m = segue::load_motion(path);
  if (!m) {
    std::fprintf(stderr, "%s\n", m.error().to_string().c_str());
    return 2;
  }
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  const double clip_mb = static_cast<double>(m->motion.clip.byte_size()) / 1048576.0;
  const double doc_mb = static_cast<double>(m->motion.clip.num_frames()) * m->motion.skeleton.num_channels() * 8 / 1048576.0;
  const double peak_mb = static_cast<double>(ru.ru_maxrss - before) / 1024.0;
  std::printf("%.1f %.1f %.1f\n", peak_mb, clip_mb, doc_mb);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 3 && std::string(argv[1]) == "--peak") return peak_child(argv[2]);
  std::vector<std::pair<std::string, std::string>> files;
  if (auto s = largest_shared(); !s.empty()) files.push_back({"largest_shared", s});
  files.push_back({"generated_30x100k", generated_file()});
  for (const auto& [label, path] : files) {
    benchmark::RegisterBenchmark(("segue/parse/" + label).c_str(), bm_segue_parse, path)->Unit(benchmark::kMillisecond)->MinTime(1.0);
    benchmark::RegisterBenchmark(("segue/load/" + label).c_str(), bm_segue_load, path)->Unit(benchmark::kMillisecond)->MinTime(1.0);
    benchmark::RegisterBenchmark(("assimp/import/" + label).c_str(), bm_assimp, path)->Unit(benchmark::kMillisecond)->MinTime(1.0);
  }
  benchmark::Initialize(&argc, argv);
  Collect rep;
  benchmark::RunSpecifiedBenchmarks(&rep);

  std::printf("\n%-20s %10s %14s %14s %14s %9s %9s\n", "file", "MB", "segue parse", "segue load", "assimp", "parse/as", "load/as");
  for (const auto& [label, path] : files) {
    const double mb = static_cast<double>(fs::file_size(path)) / 1e6;
    const double p = rep.seconds["segue/parse/" + label], l = rep.seconds["segue/load/" + label], a = rep.seconds["assimp/import/" + label];
    if (p <= 0 || l <= 0 || a <= 0) continue;
    std::printf("%-20s %10.1f %9.0f MB/s %9.0f MB/s %9.0f MB/s %8.1fx %8.1fx\n", label.c_str(), mb, mb / p, mb / l, mb / a, a / p, a / l);
  }
  std::printf("\npeak memory of a fresh process loading the file to a clip:\n");
  for (const auto& [label, path] : files) {
    const std::string cmd = std::string("'") + argv[0] + "' --peak '" + path + "'";
    FILE* f = popen(cmd.c_str(), "r");
    double peak = 0, clip = 0, doc = 0;
    if (f && std::fscanf(f, "%lf %lf %lf", &peak, &clip, &doc) == 3)
      std::printf("%-20s peak %.1f MB, decoded clip %.1f MB (%.2fx), document values %.1f MB\n", label.c_str(), peak, clip, peak / clip, doc);
    if (f) pclose(f);
  }
  return 0;
}
