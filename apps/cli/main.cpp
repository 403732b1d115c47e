// segue: command-line front end. Each subcommand is a thin client of the public library API.
// Exit codes: 0 ok, 1 usage, 2 bad input, 3 internal error. Errors go to stderr.
//
// Commands (one line each; the table in main() registers them):
//   info     FILE... [--json]            what a motion file holds
//   convert  IN OUT [options]            BVH or ASF/AMC in, BVH out
//   sample   OUT_DIR                     write the built-in sample motions
//   map      IN [--to DEF] [--json]      proposed joint mapping onto a skeleton definition
//   retarget IN OUT [--to DEF|T.bvh]     motion onto another skeleton (align or lengths)
//   archive  index DIR | list            SQLite catalog of a motion library, static HTML
//   build    DB CLIP...|DIR              motion database of pruned transitions (Lee et al. 2002)
//   graph    DB [--json]                 what a motion database holds
//   transitions DB --clip C --frame F    the options at one frame
#include <CLI/CLI.hpp>
#include <string_view>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "retarget_to.h"
#include "progress.h"
#include "segue/archive/catalog.h"
#include "segue/base/allocator.h"
#include "segue/clip/edit.h"
#include "segue/clip/fk.h"
#include "segue/database/database.h"
#include "segue/io/bvh.h"
#include "segue/io/load.h"
#include "segue/retarget/joint_map.h"
#include "segue/retarget/retarget.h"
#include "segue/sample/locomotion.h"

namespace {

using namespace segue;
namespace fs = std::filesystem;

using cli::kBadInput;
using cli::kInternal;
using cli::kOk;
using cli::kUsage;

// Options every command that reads motion files shares.
struct ReadFlags {
  std::string offset_mode = "auto";
  std::string asf;
  double amc_fps = 120;
  bool accept_mismatch = false;

  void add(CLI::App& app) {
    app.add_option("--offset-mode", offset_mode, "How BVH position channels combine with OFFSET: auto (decide from the data), add, replace")
        ->check(CLI::IsMember({"auto", "add", "replace"}));
    app.add_option("--asf", asf, "ASF skeleton for an AMC file (default: <subject>.asf beside it)");
    app.add_option("--amc-fps", amc_fps, "Frame rate of AMC files, which do not store one (CMU: 120)")->check(CLI::PositiveNumber);
    app.add_flag("--accept-frame-count-mismatch", accept_mismatch, "Warn instead of failing when a BVH 'Frames:' count disagrees with its data");
  }
  LoadOptions options() const {
    LoadOptions o;
    o.offset_mode = *offset_mode_from_name(offset_mode);
    o.asf_path = asf;
    o.amc_frame_time = 1.0 / amc_fps;
    o.bvh.accept_frame_count_mismatch = accept_mismatch;
    return o;
  }
};

void print_warnings(const LoadedMotion& m) {
  for (const auto& w : m.warnings) std::fprintf(stderr, "segue: warning: %s\n", w.c_str());
}

std::string fmt_double(double v, int prec = 6) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*g", prec, v);
  return b;
}

// ---- info -------------------------------------------------------------------------------------------
nlohmann::json info_json(const std::string& path, const LoadedMotion& lm) {
  const Skeleton& s = lm.motion.skeleton;
  const Clip& c = lm.motion.clip;
  const Bounds b = motion_bounds(s, c);
  nlohmann::json j;
  j["file"] = path;
  j["format"] = lm.format;
  if (!lm.skeleton_path.empty()) j["skeleton_file"] = lm.skeleton_path;
  j["joints"] = s.num_joints();
  j["end_sites"] = s.num_end_sites();
  j["channels"] = s.num_channels();
  j["frames"] = c.num_frames();
  j["frame_time"] = c.frame_time();
  j["fps"] = 1.0 / c.frame_time();
  j["duration"] = c.duration();
  j["root"] = s.name(0);
  j["signature"] = s.signature();
  j["bounds"] = {{"min", {b.min.x, b.min.y, b.min.z}}, {"max", {b.max.x, b.max.y, b.max.z}}};
  if (lm.format == "bvh") {
    j["offset_mode"] = std::string(offset_mode_name(lm.bvh.offset_mode));
    j["offset_mode_reason"] = lm.bvh.reason;
  }
  j["warnings"] = lm.warnings;
  return j;
}

int cmd_info(const std::vector<std::string>& files, bool json, const ReadFlags& flags) {
  nlohmann::json all = nlohmann::json::array();
  int status = kOk;
  cli::Progress progress("info", files.size(), "files");
  for (const auto& path : files) {
    auto r = load_motion(path, flags.options());
    progress.advance();
    if (!r) {
      std::fprintf(stderr, "segue: %s\n", r.error().to_string().c_str());
      status = kBadInput;
      continue;
    }
    print_warnings(*r);
    const nlohmann::json j = info_json(path, *r);
    if (json) {
      all.push_back(j);
      continue;
    }
    std::printf("%s\n", path.c_str());
    std::printf("  format      %s%s\n", r->format.c_str(), r->skeleton_path.empty() ? "" : (" (skeleton " + r->skeleton_path + ")").c_str());
    std::printf("  joints      %d (+%d end sites), root '%s'\n", j["joints"].get<int>(), j["end_sites"].get<int>(), j["root"].get<std::string>().c_str());
    std::printf("  channels    %d\n", j["channels"].get<int>());
    std::printf("  frames      %d\n", j["frames"].get<int>());
    std::printf("  frame time  %s s (%s fps)\n", fmt_double(r->motion.clip.frame_time(), 8).c_str(), fmt_double(1.0 / r->motion.clip.frame_time(), 6).c_str());
    std::printf("  duration    %s s\n", fmt_double(r->motion.clip.duration(), 6).c_str());
    if (r->format == "bvh") std::printf("  offsets     %s: %s\n", offset_mode_name(r->bvh.offset_mode).data(), r->bvh.reason.c_str());
    const auto& mn = j["bounds"]["min"];
    const auto& mx = j["bounds"]["max"];
    std::printf("  bounds      min (%s, %s, %s)  max (%s, %s, %s)\n", fmt_double(mn[0]).c_str(), fmt_double(mn[1]).c_str(), fmt_double(mn[2]).c_str(),
                fmt_double(mx[0]).c_str(), fmt_double(mx[1]).c_str(), fmt_double(mx[2]).c_str());
    std::printf("  signature   %s\n", j["signature"].get<std::string>().c_str());
  }
  progress.finish();
  if (json) std::printf("%s\n", all.dump(2).c_str());
  return status;
}

// ---- convert ----------------------------------------------------------------------------------------
struct ConvertFlags {
  std::string rotation_order;
  double scale = 1;
  double fps = 0;
  std::string frames;
};

// "A:B" with either side optional and negative values counting from the end; B exclusive.
bool parse_range(const std::string& s, int n, int& a, int& b) {
  const auto colon = s.find(':');
  if (colon == std::string::npos) return false;
  auto num = [n](const std::string& t, int dflt, int& out) {
    if (t.empty()) { out = dflt; return true; }
    try {
      std::size_t used = 0;
      const int v = std::stoi(t, &used);
      if (used != t.size()) return false;
      out = v < 0 ? n + v : v;
      return true;
    } catch (...) {
      return false;
    }
  };
  if (!num(s.substr(0, colon), 0, a) || !num(s.substr(colon + 1), n, b)) return false;
  a = std::clamp(a, 0, n);
  b = std::clamp(b, 0, n);
  return a <= b;
}

int cmd_convert(const std::string& in, const std::string& out, const ConvertFlags& cf, const ReadFlags& flags) {
  auto r = load_motion(in, flags.options());
  if (!r) {
    std::fprintf(stderr, "segue: %s\n", r.error().to_string().c_str());
    return kBadInput;
  }
  print_warnings(*r);
  Skeleton skel = r->motion.skeleton;
  Clip clip = std::move(r->motion.clip);
  if (!cf.frames.empty()) {
    int a = 0, b = 0;
    if (!parse_range(cf.frames, clip.num_frames(), a, b)) {
      std::fprintf(stderr, "segue: --frames %s: expected A:B (first frame, one past the last; either may be empty or negative)\n", cf.frames.c_str());
      return kUsage;
    }
    clip = clip_slice(clip, a, b);
  }
  if (cf.fps > 0) clip = clip_resample(clip, 1.0 / cf.fps);
  if (cf.scale != 1.0) {
    skel = skeleton_scaled(skel, cf.scale);
    clip_scale(clip, cf.scale);
  }
  BvhExportOptions eo;
  if (!cf.rotation_order.empty()) eo.rotation_order = euler_order_from_name(cf.rotation_order);
  const BvhDocument doc = bvh_from_motion(skel, clip, eo);
  if (auto s = save_bvh(doc, out); !s) {
    std::fprintf(stderr, "segue: %s\n", s.error().to_string().c_str());
    return kBadInput;
  }
  std::fprintf(stderr, "segue: wrote %s (%d joints, %d frames at %s fps; offsets read as %s)\n", out.c_str(), skel.num_joints(), clip.num_frames(),
               fmt_double(1.0 / clip.frame_time()).c_str(), r->format == "bvh" ? offset_mode_name(r->bvh.offset_mode).data() : "asf");
  return kOk;
}

// ---- sample -----------------------------------------------------------------------------------------
int cmd_sample(const std::string& dir, double fps) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    std::fprintf(stderr, "segue: cannot create %s: %s\n", dir.c_str(), ec.message().c_str());
    return kBadInput;
  }
  const Skeleton skel = sample_humanoid();
  for (const auto& spec : builtin_sample_specs()) {
    const Clip clip = generate_locomotion(skel, spec, fps);
    const std::string path = (fs::path(dir) / (spec.name + ".bvh")).string();
    if (auto s = save_bvh(bvh_from_motion(skel, clip), path); !s) {
      std::fprintf(stderr, "segue: %s\n", s.error().to_string().c_str());
      return kBadInput;
    }
    std::printf("%s  %d frames, %.1f s\n", path.c_str(), clip.num_frames(), clip.duration());
  }
  return kOk;
}

// ---- map / retarget -----------------------------------------------------------------------------
struct MapFlags {
  std::string to = "humanoid";
  std::string map_file;
};

Result<MapOverrides> overrides_from(const MapFlags& mf) {
  if (mf.map_file.empty()) return MapOverrides{};
  return load_map_overrides(mf.map_file);
}

nlohmann::json map_json(const Skeleton& s, const SkeletonDefinition& def, const JointMap& m) {
  nlohmann::json j;
  j["definition"] = def.name;
  j["mapped"] = m.num_mapped();
  j["joints"] = nlohmann::json::array();
  for (std::size_t d = 0; d < def.joints.size(); ++d) {
    const auto& mj = m.joints[d];
    j["joints"].push_back({{"joint", def.joints[d].name},
                           {"source", mj.source >= 0 ? nlohmann::json(s.name(mj.source)) : nlohmann::json(nullptr)},
                           {"method", std::string(map_method_name(mj.method))},
                           {"confidence", mj.confidence}});
  }
  nlohmann::json folded = nlohmann::json::object();
  for (int sj = 0; sj < s.num_joints(); ++sj) {
    if (m.target_of_source[static_cast<std::size_t>(sj)] >= 0) continue;
    int a = s.parent(sj);
    while (a >= 0 && m.target_of_source[static_cast<std::size_t>(a)] < 0) a = s.parent(a);
    folded[s.name(sj)] = a >= 0 ? nlohmann::json(def.joints[static_cast<std::size_t>(m.target_of_source[static_cast<std::size_t>(a)])].name) : nlohmann::json(nullptr);
  }
  j["folded"] = folded;
  j["warnings"] = m.warnings;
  return j;
}

int cmd_map(const std::string& in, const MapFlags& mf, bool json, const ReadFlags& flags) {
  auto lm = load_motion(in, flags.options());
  if (!lm) return std::fprintf(stderr, "segue: %s\n", lm.error().to_string().c_str()), kBadInput;
  auto def = find_definition(mf.to);
  if (!def) return std::fprintf(stderr, "segue: %s\n", def.error().to_string().c_str()), kBadInput;
  auto ov = overrides_from(mf);
  if (!ov) return std::fprintf(stderr, "segue: %s\n", ov.error().to_string().c_str()), kBadInput;
  auto m = map_joints(lm->motion.skeleton, &lm->motion.clip, *def, *ov);
  if (!m) return std::fprintf(stderr, "segue: %s: %s\n", in.c_str(), m.error().to_string().c_str()), kBadInput;
  const auto j = map_json(lm->motion.skeleton, *def, *m);
  if (json) {
    std::printf("%s\n", j.dump(2).c_str());
    return kOk;
  }
  std::printf("%s -> %s: %d of %zu joints mapped\n", in.c_str(), def->name.c_str(), m->num_mapped(), def->joints.size());
  for (const auto& e : j["joints"])
    std::printf("  %-14s <- %-34s %-9s %.2f\n", e["joint"].get<std::string>().c_str(), e["source"].is_null() ? "(none: stays at rest)" : e["source"].get<std::string>().c_str(),
                e["method"].get<std::string>().c_str(), e["confidence"].get<double>());
  if (!j["folded"].empty()) {
    std::printf("  folded into their mapped ancestor:");
    for (const auto& [k, v] : j["folded"].items()) std::printf(" %s", k.c_str());
    std::printf("\n");
  }
  for (const auto& w : m->warnings) std::fprintf(stderr, "segue: warning: %s\n", w.c_str());
  return kOk;
}

struct RetargetFlags {
  std::string method = "align";
  bool report = false;
  bool fix_feet = false;
};

int cmd_retarget(const std::string& in, const std::string& out, const MapFlags& mf, const RetargetFlags& rf, const ReadFlags& flags) {
  auto lm = load_motion(in, flags.options());
  if (!lm) return std::fprintf(stderr, "segue: %s\n", lm.error().to_string().c_str()), kBadInput;
  auto ov = overrides_from(mf);
  if (!ov) return std::fprintf(stderr, "segue: %s\n", ov.error().to_string().c_str()), kBadInput;
  RetargetOptions ro;
  ro.method = rf.method == "lengths" ? RetargetMethod::Lengths : RetargetMethod::Align;
  ro.fix_feet = rf.fix_feet;
  std::vector<std::string> warnings;
  auto r = cli::retarget_onto(lm->motion.skeleton, lm->motion.clip, in, mf.to, *ov, flags.options(), ro, warnings);
  for (const auto& w : warnings) std::fprintf(stderr, "segue: warning: %s\n", w.c_str());
  if (!r) return std::fprintf(stderr, "segue: %s\n", r.error().to_string().c_str()), kBadInput;
  if (auto s = save_bvh(bvh_from_motion(r->skeleton, r->clip), out); !s)
    return std::fprintf(stderr, "segue: %s\n", s.error().to_string().c_str()), kBadInput;
  const RetargetReport& rep = r->report;
  std::fprintf(stderr, "segue: wrote %s (%d joints, %d frames; %d target joints driven, root scale %.4g; bone direction error mean %.2g, max %.2g degrees)\n",
               out.c_str(), r->skeleton.num_joints(), r->clip.num_frames(), rep.mapped, rep.scale, rep.mean_deg, rep.max_deg);
  if (rf.report) {
    std::printf("%-16s %12s %12s\n", "bone", "mean deg", "max deg");
    for (const auto& b : rep.bones) std::printf("%-16s %12.3g %12.3g\n", b.joint.c_str(), b.mean_deg, b.max_deg);
  }
  return kOk;
}

// ---- archive ------------------------------------------------------------------------------------
int cmd_archive_index(const std::string& dir, const std::string& catalog, const std::string& html) {
  std::unique_ptr<cli::Progress> bar;
  IndexOptions o;
  o.progress = [&bar](int done, int total) {
    if (!bar) bar = std::make_unique<cli::Progress>("index", static_cast<std::size_t>(total), "files");
    bar->advance();
    if (done == total) bar->finish();
  };
  auto st = index_archive(dir, catalog, o);
  if (!st) return std::fprintf(stderr, "segue: %s\n", st.error().to_string().c_str()), kBadInput;
  std::printf("%s: %d motion files, %d read, %d unchanged, %d removed, %d unreadable (%.2f s)\n", catalog.c_str(), st->scanned, st->read, st->unchanged,
              st->removed, st->failed, st->seconds);
  if (!html.empty()) {
#ifdef SEGUE_WITH_VIEW
    if (const int t = cli::render_thumbnails(dir, catalog, html); t != kOk) return t;
#endif
    if (auto s = write_archive_html(catalog, html); !s) return std::fprintf(stderr, "segue: %s\n", s.error().to_string().c_str()), kBadInput;
    std::printf("%s/index.html\n", html.c_str());
  }
  return kOk;
}

int cmd_archive_list(const std::string& catalog, const std::string& family, const std::string& category, bool json) {
  ListFilter f;
  if (!family.empty()) f.family = family;
  if (!category.empty()) f.category = category;
  auto rows = list_archive(catalog, f);
  if (!rows) return std::fprintf(stderr, "segue: %s\n", rows.error().to_string().c_str()), kBadInput;
  if (json) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& e : *rows)
      a.push_back({{"path", e.path}, {"category", e.category}, {"size", e.size}, {"hash", e.hash}, {"format", e.format}, {"family", e.family},
                   {"signature", e.signature}, {"joints", e.joints}, {"frames", e.frames}, {"fps", e.fps}, {"duration", e.duration}, {"root", e.root},
                   {"mapping", e.mapping}, {"mapping_note", e.mapping_note}, {"error", e.error}});
    std::printf("%s\n", a.dump(2).c_str());
    return kOk;
  }
  for (const auto& e : *rows) {
    if (!e.error.empty()) {
      std::printf("%-60s ERROR %s\n", e.path.c_str(), e.error.c_str());
      continue;
    }
    std::printf("%-60s %-7s %4d joints %6d frames %6.1f fps %8.2f s  %-28s map %s\n", e.path.c_str(), e.format.c_str(), e.joints, e.frames, e.fps, e.duration,
                e.family.c_str(), e.mapping.c_str());
  }
  return kOk;
}

}  // namespace

int main(int argc, char** argv) {
  // Batch commands reuse freed memory instead of faulting fresh pages in (base/allocator.h); the
  // interactive viewer keeps the allocator's default and gives memory back.
  if (argc < 2 || std::string_view(argv[1]) != "view") segue::keep_freed_memory();
  try {
    CLI::App app{"segue: read, convert and synthesize motion-capture data"};
    app.require_subcommand(1);
    app.set_version_flag("--version", "segue 0.1.0");
    app.footer("Exit codes: 0 ok, 1 usage, 2 bad input, 3 internal error.");
    int rc = kOk;

    ReadFlags info_flags;
    std::vector<std::string> info_files;
    bool info_json_out = false;
    auto* info = app.add_subcommand("info", "Show what motion files hold: joints, channels, frames, timing, bounds, signature");
    info->add_option("files", info_files, "BVH, ASF or AMC files")->required()->check(CLI::ExistingFile);
    info->add_flag("--json", info_json_out, "Print JSON instead of text");
    info_flags.add(*info);
    info->callback([&] { rc = cmd_info(info_files, info_json_out, info_flags); });

    ReadFlags conv_flags;
    ConvertFlags cf;
    std::string conv_in, conv_out;
    auto* convert = app.add_subcommand("convert", "Convert BVH or ASF/AMC to BVH that Blender, Assimp and three.js read alike");
    convert->add_option("in", conv_in, "Input: .bvh, .amc (with its .asf) or .asf")->required()->check(CLI::ExistingFile);
    convert->add_option("out", conv_out, "Output .bvh (written atomically)")->required();
    convert->add_option("--rotation-order", cf.rotation_order, "Euler order for every joint (XYZ XZY YXZ YZX ZXY ZYX); default: each joint's own")
        ->check([](const std::string& s) { return euler_order_from_name(s) ? std::string() : "expected one of XYZ XZY YXZ YZX ZXY ZYX"; });
    convert->add_option("--scale", cf.scale, "Multiply all lengths by S")->check(CLI::PositiveNumber);
    convert->add_option("--fps", cf.fps, "Resample to F frames per second (slerp)")->check(CLI::PositiveNumber);
    convert->add_option("--frames", cf.frames, "Keep frames A:B (0-based, B exclusive, negative from the end)");
    conv_flags.add(*convert);
    convert->callback([&] { rc = cmd_convert(conv_in, conv_out, cf, conv_flags); });

    std::string sample_dir;
    double sample_fps = 30;
    auto* sample = app.add_subcommand("sample", "Write the built-in procedural sample motions (walk, run, turns, idle) as BVH");
    sample->add_option("out_dir", sample_dir, "Folder to write into")->required();
    sample->add_option("--fps", sample_fps, "Frame rate")->check(CLI::PositiveNumber);
    sample->callback([&] { rc = cmd_sample(sample_dir, sample_fps); });

    ReadFlags map_flags;
    MapFlags mf;
    std::string map_in;
    bool map_json_out = false;
    auto* map = app.add_subcommand("map", "Show how a file's joints map onto a skeleton definition (name, synonym, chain; confidence)");
    map->add_option("in", map_in, "Motion file")->required()->check(CLI::ExistingFile);
    map->add_option("--to", mf.to, "Definition name (data/skeletons/NAME.json) or a .json file")->capture_default_str();
    map->add_option("--map", mf.map_file, "JSON overrides: {\"map\": {\"LeftUpArm\": \"mixamorig:LeftArm\", \"Spine1\": null}}")->check(CLI::ExistingFile);
    map->add_flag("--json", map_json_out, "Print JSON");
    map_flags.add(*map);
    map->callback([&] { rc = cmd_map(map_in, mf, map_json_out, map_flags); });

    ReadFlags rt_flags;
    MapFlags rmf;
    RetargetFlags rf;
    std::string rt_in, rt_out;
    auto* rt = app.add_subcommand("retarget", "Move a motion onto another skeleton and write BVH");
    rt->add_option("in", rt_in, "Motion file")->required()->check(CLI::ExistingFile);
    rt->add_option("out", rt_out, "Output .bvh")->required();
    rt->add_option("--to", rmf.to, "Definition name or .json, or a target .bvh whose skeleton to use")->capture_default_str();
    rt->add_option("--method", rf.method, "align (target keeps its rest pose; bones point where the source's do) or lengths (source angles, target bone lengths)")
        ->check(CLI::IsMember({"align", "lengths"}))
        ->capture_default_str();
    rt->add_option("--map", rmf.map_file, "JSON mapping overrides (see segue map --help)")->check(CLI::ExistingFile);
    rt->add_flag("--report", rf.report, "Print per-bone direction fidelity");
    rt->add_flag("--fix-feet", rf.fix_feet, "Two-bone IK so planted feet keep their scaled height (bends thigh and shin away from the source's directions while planted)");
    rt_flags.add(*rt);
    rt->callback([&] { rc = cmd_retarget(rt_in, rt_out, rmf, rf, rt_flags); });

    auto* archive = app.add_subcommand("archive", "An indexed catalog of a motion library (SQLite), with a static HTML view");
    archive->require_subcommand(1);
    std::string ar_dir, ar_catalog = "segue-archive.sqlite", ar_html, ar_family, ar_category;
    bool ar_json = false;
    auto* ar_index = archive->add_subcommand("index", "Scan a folder tree of BVH/ASF/AMC files into the catalog; re-indexing reads only changed files");
    ar_index->add_option("dir", ar_dir, "Folder to scan")->required()->check(CLI::ExistingDirectory);
    ar_index->add_option("--catalog", ar_catalog, "Catalog file")->capture_default_str();
    ar_index->add_option("--html", ar_html, "Also write OUT_DIR/index.html");
    ar_index->callback([&] { rc = cmd_archive_index(ar_dir, ar_catalog, ar_html); });
    auto* ar_list = archive->add_subcommand("list", "List catalogued files");
    ar_list->add_option("--catalog", ar_catalog, "Catalog file")->capture_default_str();
    ar_list->add_option("--family", ar_family, "Only this skeleton family (label or signature)");
    ar_list->add_option("--category", ar_category, "Only this category (folder)");
    ar_list->add_flag("--json", ar_json, "Print JSON");
    ar_list->callback([&] { rc = cmd_archive_list(ar_catalog, ar_family, ar_category, ar_json); });

    cli::add_database_commands(app, rc);
    cli::add_plot_command(app, rc);
    cli::add_synth_command(app, rc);
    cli::add_export_command(app, rc);
#ifdef SEGUE_WITH_VIEW
    cli::add_render_command(app, rc);
#endif
#ifdef SEGUE_WITH_VIEWER
    cli::add_view_command(app, rc);
#endif

    try {
      app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
      const int code = app.exit(e);
      return code == 0 ? kOk : kUsage;
    }
    return rc;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "segue: internal error: %s\n", e.what());
    return kInternal;
  }
}
