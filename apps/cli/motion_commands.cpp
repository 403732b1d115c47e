// segue info, convert and sample: what motion files hold, BVH out, the built-in samples.
#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "options.h"
#include "progress.h"
#include "segue/clip/edit.h"
#include "segue/clip/fk.h"
#include "segue/io/bvh.h"
#include "segue/io/load.h"
#include "segue/sample/locomotion.h"

namespace segue::cli {
namespace {
namespace fs = std::filesystem;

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

int cmd_convert(const std::string& in, const OutputArg& output, const ConvertFlags& cf, const ReadFlags& flags) {
  if (const std::string p = output.problem(); !p.empty()) return std::fprintf(stderr, "segue convert: %s\n", p.c_str()), kUsage;
  const std::string& out = output.path();
  if (const std::string e = output_extension(out, {".bvh"}, "convert writes BVH (segue export writes .glb and .blend)"); !e.empty())
    return std::fprintf(stderr, "segue: %s\n", e.c_str()), kUsage;
  auto r = load_motion(in, flags.options());
  if (!r) {
    std::fprintf(stderr, "segue: %s\n", r.error().to_string().c_str());
    return kBadInput;
  }
  print_warnings(*r);
  Skeleton skel = r->motion.skeleton;
  Clip clip = std::move(r->motion.clip);
  if (!cf.frames.empty()) {
    auto range = parse_frames(cf.frames, clip.num_frames());
    if (!range) {
      std::fprintf(stderr, "segue: %s: %s\n", in.c_str(), range.error().message.c_str());
      return kUsage;
    }
    clip = clip_slice(clip, range->first, range->second);
  }
  if (cf.fps > 0) {
    const double frames = clip.duration() * cf.fps + 1;
    if (const std::string m =
            memory_problem(frames * skel.num_joints() * kBytesPerJointFrame, "--fps " + fmt_double(cf.fps) + " (" + fmt_double(frames, 4) + " frames)");
        !m.empty())
      return std::fprintf(stderr, "segue: %s: %s\n", in.c_str(), m.c_str()), kUsage;
    clip = clip_resample(clip, 1.0 / cf.fps);
  }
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
  if (r->format == "bvh" || r->format.rfind("asf", 0) == 0)
    std::printf("wrote %s (%d joints, %d frames at %s fps; offsets read as %s)\n", out.c_str(), skel.num_joints(), clip.num_frames(),
                fmt_double(1.0 / clip.frame_time()).c_str(), r->format == "bvh" ? offset_mode_name(r->bvh.offset_mode).data() : "asf");
  else
    std::printf("wrote %s (%d joints, %d frames at %s fps; from %s, bind pose as rest)\n", out.c_str(), skel.num_joints(), clip.num_frames(),
                fmt_double(1.0 / clip.frame_time()).c_str(), r->format.c_str());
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

}  // namespace

void add_motion_commands(CLI::App& app, int& rc) {
  // Option storage must outlive parsing: static, as each add_* function runs once per process.
  static ReadFlags info_flags;
  static std::vector<std::string> info_files;
  static bool info_json_out = false;
  auto* info = app.add_subcommand("info", "Show what motion files hold: joints, channels, frames, timing, bounds, signature");
  info->add_option("files", info_files, "BVH, ASF or AMC files")->required()->check(CLI::ExistingFile);
  info->add_flag("--json", info_json_out, "Print JSON instead of text");
  info_flags.add(*info);
  info->callback([&] { rc = cmd_info(info_files, info_json_out, info_flags); });

  static ReadFlags conv_flags;
  static ConvertFlags cf;
  static std::string conv_in;
  static OutputArg conv_out;
  auto* convert = app.add_subcommand("convert", "Convert BVH or ASF/AMC to BVH that Blender, Assimp and three.js read alike");
  convert->add_option("in", conv_in, "Input: .bvh, .amc (with its .asf), .asf, .fbx, .glb or .gltf")->required()->check(CLI::ExistingFile);
  conv_out.add(*convert, "Output .bvh (written atomically)", true);
  convert->add_option("--rotation-order", cf.rotation_order, "Euler order for every joint (XYZ XZY YXZ YZX ZXY ZYX); default: each joint's own")
      ->check([](const std::string& s) { return euler_order_from_name(s) ? std::string() : "expected one of XYZ XZY YXZ YZX ZXY ZYX"; });
  convert->add_option("--scale", cf.scale, "Multiply all lengths by S")->check(positive());
  convert->add_option("--fps", cf.fps, "Resample to F frames per second (slerp; 0: keep the file's rate)")->check(frame_rate(true));
  convert->add_option("--frames", cf.frames,
                      "Keep frames A:B (0-based, B exclusive; either may be left out; negative: from the end) or frame A (default: all)");
  conv_flags.add(*convert);
  convert->callback([&] { rc = cmd_convert(conv_in, conv_out, cf, conv_flags); });

  static std::string sample_dir;
  static double sample_fps = 30;
  auto* sample = app.add_subcommand("sample", "Write the built-in procedural sample motions (walk, run, turns, idle) as BVH");
  sample->add_option("out_dir", sample_dir, "Folder to write into")->required();
  sample->add_option("--fps", sample_fps, "Frame rate")->check(frame_rate());
  sample->callback([&] { rc = cmd_sample(sample_dir, sample_fps); });
}

}  // namespace segue::cli
