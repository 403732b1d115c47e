#include <algorithm>
#include <cmath>

#include "detail/number.h"
#include "segue/io/bvh.h"
#include "segue/base/file.h"

namespace segue {

namespace {
// Indentation is capped: readers ignore it, and a deeply nested file must not grow quadratically.
void indent(std::string& out, int depth) { out.append(static_cast<std::size_t>(std::min(depth, 32)), '\t'); }
void offset_line(std::string& out, int depth, Vec3 o) {
  indent(out, depth);
  out += "OFFSET ";
  detail::append_double(out, o.x);
  out += ' ';
  detail::append_double(out, o.y);
  out += ' ';
  detail::append_double(out, o.z);
  out += '\n';
}
}  // namespace

std::string write_bvh(const BvhDocument& doc) {
  std::string out;
  // ~10 bytes a value is typical; reserving avoids repeated growth on large clips.
  out.reserve(4096 + doc.values.size() * 11);
  out += "HIERARCHY\n";
  std::vector<int> open;  // stack of open joints
  std::size_t next_site = 0;
  auto close_to = [&](int parent) {
    while (!open.empty() && open.back() != parent) {
      open.pop_back();
      indent(out, static_cast<int>(open.size()));
      out += "}\n";
    }
  };
  auto emit_sites = [&](int slot) {
    while (next_site < doc.end_sites.size() && doc.end_sites[next_site].slot == slot) {
      const BvhEndSite& e = doc.end_sites[next_site++];
      close_to(e.parent);
      const int depth = static_cast<int>(open.size());
      indent(out, depth);
      out += "End Site\n";
      indent(out, depth);
      out += "{\n";
      offset_line(out, depth + 1, e.offset);
      indent(out, depth);
      out += "}\n";
    }
  };
  for (std::size_t j = 0; j < doc.joints.size(); ++j) {
    emit_sites(static_cast<int>(j));
    const BvhJoint& jt = doc.joints[j];
    close_to(jt.parent);
    const int depth = static_cast<int>(open.size());
    indent(out, depth);
    out += jt.parent < 0 ? "ROOT " : "JOINT ";
    out += jt.name;
    out += '\n';
    indent(out, depth);
    out += "{\n";
    offset_line(out, depth + 1, jt.offset);
    indent(out, depth + 1);
    out += "CHANNELS ";
    out += std::to_string(jt.channels.count);
    for (int c = 0; c < jt.channels.count; ++c) {
      out += ' ';
      out += channel_name(jt.channels[c]);
    }
    out += '\n';
    open.push_back(static_cast<int>(j));
  }
  emit_sites(static_cast<int>(doc.joints.size()));
  close_to(-1);
  out += "MOTION\nFrames: ";
  out += std::to_string(doc.num_frames);
  out += "\nFrame Time: ";
  detail::append_double(out, doc.frame_time);
  out += '\n';
  const auto C = static_cast<std::size_t>(doc.num_channels);
  for (int f = 0; f < doc.num_frames; ++f) {
    const double* v = doc.frame(f);
    for (std::size_t c = 0; c < C; ++c) {
      if (c) out += ' ';
      detail::append_double(out, v[c]);
    }
    out += '\n';
  }
  return out;
}

// A file that says "nan" or "Frame Time: inf" is one no reader takes (segue's own refuses it), so
// it is never written: the error says which frame and channel.
Status save_bvh(const BvhDocument& doc, const std::string& path) {
  if (!(std::isfinite(doc.frame_time) && doc.frame_time > 0)) return Error("cannot write a frame time of " + std::to_string(doc.frame_time) + " s", path);
  const std::size_t n = doc.values.size();
  for (std::size_t k = 0; k < n; ++k)
    if (!std::isfinite(doc.values.data()[k])) {
      const std::size_t c = static_cast<std::size_t>(std::max(1, doc.num_channels));
      return Error("cannot write frame " + std::to_string(k / c) + ", channel " + std::to_string(k % c) + ": not a finite number", path);
    }
  return write_file_atomic(path, write_bvh(doc));
}

}  // namespace segue
