// BVH reader. Sections: 1. cursor over the text (line/column tracking)  2. hierarchy
// 3. motion header  4. motion data (parallel, in place)  5. entry points.
#include <algorithm>
#include <cstring>
#include <thread>

#include "detail/number.h"
#include "segue/io/bvh.h"
#include "segue/base/file.h"
#include "segue/base/parallel.h"
#include "segue/base/text.h"

namespace segue {
namespace {

// ---- 1. cursor ---------------------------------------------------------------------------------
// Line breaks are "\n", "\r\n" or a lone "\r"; lines and columns are 1-based.
class Cursor {
 public:
  Cursor(std::string_view text, std::string_view file) : b_(text.data()), p_(text.data()), e_(text.data() + text.size()), file_(file) {}

  bool at_end() const { return p_ >= e_; }
  const char* pos() const { return p_; }
  const char* end() const { return e_; }
  void set_pos(const char* p) { p_ = p; }  // forward only, same line bookkeeping rules apply
  int line() const { return line_; }
  int column() const { return static_cast<int>(p_ - line_start_) + 1; }

  // Skips spaces, tabs and line breaks (and form feeds / vertical tabs).
  void skip_space() {
    while (p_ < e_) {
      const char c = *p_;
      if (c == ' ' || c == '\t' || c == '\f' || c == '\v') {
        ++p_;
      } else if (c == '\n' || c == '\r') {
        newline();
      } else {
        break;
      }
    }
  }
  // Skips spaces and tabs only.
  void skip_blank() {
    while (p_ < e_ && (*p_ == ' ' || *p_ == '\t' || *p_ == '\f' || *p_ == '\v')) ++p_;
  }
  bool at_line_end() const { return p_ >= e_ || *p_ == '\n' || *p_ == '\r'; }
  // Consumes one line break at p_ (which must be at \r or \n).
  void newline() {
    if (*p_ == '\r' && p_ + 1 < e_ && p_[1] == '\n') ++p_;
    ++p_;
    ++line_;
    line_start_ = p_;
  }
  // The next whitespace-delimited word (no line breaks skipped before it: call skip_space first).
  std::string_view word() {
    const char* s = p_;
    while (p_ < e_ && !is_space(*p_)) ++p_;
    return {s, static_cast<std::size_t>(p_ - s)};
  }
  // The rest of the current line, trimmed of surrounding blanks; the line break is not consumed.
  std::string_view rest_of_line() {
    skip_blank();
    const char* s = p_;
    while (p_ < e_ && *p_ != '\n' && *p_ != '\r') ++p_;
    const char* t = p_;
    while (t > s && (t[-1] == ' ' || t[-1] == '\t')) --t;
    return {s, static_cast<std::size_t>(t - s)};
  }

  Error error(std::string message) const { return Error{std::move(message), std::string(file_), line(), column()}; }
  Error error_at(std::string message, int line, int column) const { return Error{std::move(message), std::string(file_), line, column}; }
  std::string_view file() const { return file_; }
  const char* begin() const { return b_; }

  static bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v'; }

 private:
  const char* b_;
  const char* p_;
  const char* e_;
  const char* line_start_ = b_;
  int line_ = 1;
  std::string_view file_;
};

std::string number_text(double v) {
  std::string s;
  detail::append_double(s, v);
  return s;
}

std::string show(std::string_view w) {
  if (w.empty()) return "end of file";
  std::string s(w.substr(0, 40));
  for (char& c : s)
    if (static_cast<unsigned char>(c) < 0x20) c = '?';
  return "'" + s + (w.size() > 40 ? "...'" : "'");
}

// ---- 2. hierarchy ------------------------------------------------------------------------------
class HierarchyParser {
 public:
  HierarchyParser(Cursor& c, BvhDocument& d) : c_(c), d_(d) {}

  Status parse() {
    c_.skip_space();
    // A UTF-8 byte order mark is tolerated.
    if (c_.end() - c_.pos() >= 3 && std::memcmp(c_.pos(), "\xEF\xBB\xBF", 3) == 0) c_.set_pos(c_.pos() + 3);
    const int hl = c_.line(), hc = c_.column();
    std::string_view w = c_.word();
    if (!iequals(w, "HIERARCHY")) return c_.error_at("expected HIERARCHY at the start of the file, found " + show(w), hl, hc);
    c_.skip_space();
    int roots = 0;
    while (true) {
      const char* save = c_.pos();
      w = c_.word();
      if (iequals(w, "ROOT")) {
        if (auto s = joint(-1, "ROOT"); !s) return s;
        ++roots;
        c_.skip_space();
        continue;
      }
      if (iequals(w, "MOTION") && roots > 0) break;
      c_.set_pos(save);
      return c_.error(std::string(roots == 0 ? "expected ROOT after HIERARCHY" : "expected ROOT or MOTION after the hierarchy") + ", found " + show(w));
    }
    return Ok{};
  }

 private:
  std::string joint_ref(int j) const { return j < 0 ? std::string() : " in joint '" + d_.joints[j].name + "'"; }

  Status read_number(double& v, int joint, const char* what) {
    c_.skip_space();
    const char* p = c_.pos();
    if (!detail::scan_double(p, c_.end(), v) || (p < c_.end() && !Cursor::is_space(*p))) {
      Cursor probe = c_;
      return c_.error(std::string("expected a number for ") + what + joint_ref(joint) + ", found " + show(probe.word()));
    }
    c_.set_pos(p);
    return Ok{};
  }

  Status read_offset(Vec3& o, int joint) {
    for (int k = 0; k < 3; ++k)
      if (auto s = read_number(o[k], joint, "OFFSET"); !s) return s;
    return Ok{};
  }

  // After "ROOT"/"JOINT": the name and '{'; pushes the new joint on the open stack.
  Status open_joint(int parent, const char* keyword) {
    std::string_view name = c_.rest_of_line();
    bool brace_on_line = false;
    if (!name.empty() && name.back() == '{') {  // "JOINT Hips {"
      brace_on_line = true;
      name.remove_suffix(1);
      while (!name.empty() && (name.back() == ' ' || name.back() == '\t')) name.remove_suffix(1);
    }
    if (name.empty()) return c_.error(std::string("expected a joint name after ") + keyword);
    if (name.find_first_of("{}") != std::string_view::npos) return c_.error(std::string("a joint name cannot contain '{' or '}': ") + show(name));
    if (d_.joints.size() >= 100000) return c_.error("more than 100000 joints: not a skeleton");
    BvhJoint j;
    j.name = std::string(name);
    j.parent = parent;
    j.first_channel = d_.num_channels;
    d_.joints.push_back(std::move(j));
    if (!brace_on_line) {
      c_.skip_space();
      const char* save = c_.pos();
      std::string_view w = c_.word();
      if (w != "{") {
        c_.set_pos(save);
        return c_.error("expected '{' after " + std::string(keyword) + " '" + std::string(name) + "', found " + show(w));
      }
    }
    open_.push_back({static_cast<int>(d_.joints.size()) - 1});
    return Ok{};
  }

  // A ROOT block and everything inside it. Iterative (an explicit stack of open joints), so a
  // file's nesting depth cannot exhaust the call stack.
  Status joint(int parent, const char* keyword) {
    if (auto s = open_joint(parent, keyword); !s) return s;
    while (!open_.empty()) {
      Open& top = open_.back();
      const int self = top.joint;
      c_.skip_space();
      const char* save = c_.pos();
      const int wl = c_.line(), wc = c_.column();
      std::string_view w = c_.word();
      if (w == "}") {
        if (!top.have_offset) return c_.error_at("expected OFFSET before '}'" + joint_ref(self), wl, wc);
        open_.pop_back();
      } else if (iequals(w, "OFFSET")) {
        if (top.have_offset) return c_.error_at("a second OFFSET" + joint_ref(self), wl, wc);
        Vec3 o;
        if (auto s = read_offset(o, self); !s) return s;
        d_.joints[self].offset = o;
        top.have_offset = true;
      } else if (iequals(w, "CHANNELS")) {
        if (top.have_channels) return c_.error_at("a second CHANNELS" + joint_ref(self), wl, wc);
        // The motion data lists channels in joint declaration order, so a joint's CHANNELS after
        // one of its child JOINTs has no place in that order (after an End Site it still has).
        if (static_cast<int>(d_.joints.size()) != self + 1)
          return c_.error_at("CHANNELS after a child JOINT" + joint_ref(self) + ": a joint's channels must come before its children", wl, wc);
        if (auto s = channels(self); !s) return s;
        top.have_channels = true;
      } else if (iequals(w, "JOINT")) {
        if (!top.have_offset) return c_.error_at("expected OFFSET before JOINT" + joint_ref(self), wl, wc);
        top.have_children = true;
        if (auto s = open_joint(self, "JOINT"); !s) return s;  // may reallocate open_: `top` is not used after
      } else if (iequals(w, "End")) {
        if (!top.have_offset) return c_.error_at("expected OFFSET before End Site" + joint_ref(self), wl, wc);
        top.have_children = true;
        if (auto s = end_site(self); !s) return s;
      } else {
        c_.set_pos(save);
        if (w.empty()) return c_.error("unexpected end of file" + joint_ref(self) + ": expected '}'");
        const std::string expected = !top.have_offset    ? "OFFSET"
            : (!top.have_channels && !top.have_children) ? "CHANNELS, JOINT, End Site or '}'"
                                                         : "JOINT, End Site or '}'";
        return c_.error("expected " + expected + joint_ref(self) + ", found " + show(w));
      }
    }
    return Ok{};
  }

  Status channels(int self) {
    c_.skip_space();
    const int nl = c_.line(), nc = c_.column();
    std::string_view w = c_.word();
    int n = -1;
    if (!w.empty() && w.size() <= 2 && std::all_of(w.begin(), w.end(), [](char ch) { return ch >= '0' && ch <= '9'; })) n = std::stoi(std::string(w));
    if (n < 0) return c_.error_at("expected a channel count after CHANNELS" + joint_ref(self) + ", found " + show(w), nl, nc);
    if (n > ChannelLayout::kMaxChannels)
      return c_.error_at("CHANNELS " + std::to_string(n) + joint_ref(self) + ": at most 9 channels (3 position, 3 rotation, 3 scale) are supported", nl, nc);
    auto& layout = d_.joints[self].channels;
    for (int i = 0; i < n; ++i) {
      c_.skip_space();
      const int l = c_.line(), col = c_.column();
      std::string_view cw = c_.word();
      auto ch = channel_from_name(cw);
      if (!ch)
        return c_.error_at(
            "expected channel " + std::to_string(i + 1) + " of " + std::to_string(n) + joint_ref(self) + " (Xposition ... Zrotation), found " + show(cw), l,
            col);
      if (!is_rotation(*ch))
        for (int k = 0; k < layout.count; ++k)
          if (layout[k] == *ch) return c_.error_at("channel " + std::string(cw) + " appears twice" + joint_ref(self), l, col);
      layout.push(*ch);
    }
    d_.num_channels += n;
    return Ok{};
  }

  Status end_site(int self) {
    c_.skip_blank();
    std::string_view site = c_.word();
    if (!iequals(site, "Site")) return c_.error("expected 'Site' after 'End'" + joint_ref(self) + ", found " + show(site));
    c_.skip_space();
    std::string_view w = c_.word();
    if (w != "{") return c_.error("expected '{' after End Site" + joint_ref(self) + ", found " + show(w));
    c_.skip_space();
    const char* save = c_.pos();
    w = c_.word();
    BvhEndSite e;
    e.parent = self;
    e.slot = static_cast<int>(d_.joints.size());
    if (iequals(w, "OFFSET")) {
      if (auto s = read_offset(e.offset, self); !s) return s;
      c_.skip_space();
      save = c_.pos();
      w = c_.word();
    }
    if (w != "}") {
      c_.set_pos(save);
      return c_.error("expected '}' to close the End Site" + joint_ref(self) + ", found " + show(w));
    }
    d_.end_sites.push_back(e);
    return Ok{};
  }

  struct Open {
    int joint;
    bool have_offset = false, have_channels = false, have_children = false;
  };
  Cursor& c_;
  BvhDocument& d_;
  std::vector<Open> open_;
};

// ---- 3. motion header ---------------------------------------------------------------------------
Status parse_motion_header(Cursor& c, BvhDocument& d) {
  c.skip_space();
  const int fl = c.line(), fc = c.column();
  std::string_view w = c.word();
  std::string_view count;
  if (iequals(w, "Frames:")) {
    c.skip_blank();
    count = c.word();
  } else if (w.size() > 7 && iequals(w.substr(0, 7), "Frames:")) {
    count = w.substr(7);
  } else if (iequals(w, "Frames")) {
    c.skip_blank();
    if (c.word() != ":") return c.error_at("expected 'Frames:' after MOTION", fl, fc);
    c.skip_blank();
    count = c.word();
  } else {
    return c.error_at("expected 'Frames:' after MOTION, found " + show(w), fl, fc);
  }
  long long n = -1;
  if (!count.empty() && count.size() <= 10 && std::all_of(count.begin(), count.end(), [](char ch) { return ch >= '0' && ch <= '9'; }))
    n = std::stoll(std::string(count));
  if (n < 0 || n > 2000000000LL) return c.error("expected a frame count after 'Frames:', found " + show(count));
  d.num_frames = static_cast<int>(n);

  c.skip_space();
  const int tl = c.line(), tc = c.column();
  std::string_view a = c.word();
  bool ok = false;
  if (iequals(a, "Frame")) {
    c.skip_blank();
    std::string_view b = c.word();
    if (iequals(b, "Time:"))
      ok = true;
    else if (iequals(b, "Time")) {
      c.skip_blank();
      ok = c.word() == ":";
    }
  }
  if (!ok) return c.error_at("expected 'Frame Time:' after the frame count, found " + show(a), tl, tc);
  c.skip_blank();
  const int nl = c.line(), nc = c.column();
  const char* p = c.pos();
  double t = 0;
  if (!detail::scan_double(p, c.end(), t) || (p < c.end() && !Cursor::is_space(*p)))
    return c.error("expected a number after 'Frame Time:', found " + show(c.word()));
  c.set_pos(p);
  if (!(t > 0) || !(t < 1e6)) return c.error_at("expected a positive frame time, found " + number_text(t), nl, nc);
  d.frame_time = t;
  // The rest of the line must be empty.
  c.skip_blank();
  if (!c.at_line_end()) return c.error("expected the end of the 'Frame Time:' line, found " + show(c.word()));
  return Ok{};
}

// ---- 4. motion data -----------------------------------------------------------------------------
// One chunk of data lines, parsed into `out` (frame-major). Lines hold exactly `channels` numbers
// separated by blanks; blank lines are skipped. Stops at the first bad line and records it.
struct ChunkError {
  enum Kind { kNone, kTooFew, kTooMany, kNotANumber } kind = kNone;
  const char* pos = nullptr;
  long long frame = 0;  // frame index within the chunk
  int value = 0;        // index of the offending value within the frame
};

struct Chunk {
  const char* begin = nullptr;
  const char* end = nullptr;
  BigVector<double> values;
  long long frames = 0;
  ChunkError error;
};

inline bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\f' || c == '\v'; }
inline bool is_space_or_eol(char c) { return is_blank(c) || c == '\n' || c == '\r'; }

void parse_chunk(Chunk& ch, int channels, BigVector<double>& out) {
  const char* p = ch.begin;
  const char* const end = ch.end;
  std::size_t used = 0;
  const auto C = static_cast<std::size_t>(channels);
  while (true) {
    while (p < end && is_space_or_eol(*p)) ++p;
    if (p >= end) break;
    if (used + C > out.size()) out.resize(std::max<std::size_t>(out.size() * 2, used + C * 64));
    double* dst = out.data() + used;
    for (int c = 0; c < channels; ++c) {
      while (p < end && is_blank(*p)) ++p;
      if (p >= end || *p == '\n' || *p == '\r') {
        ch.error = {ChunkError::kTooFew, p, ch.frames, c};
        out.resize(used);
        return;
      }
      const char* start = p;
      if (!detail::scan_double(p, end, dst[c]) || (p < end && !is_space_or_eol(*p))) {
        ch.error = {ChunkError::kNotANumber, start, ch.frames, c};
        out.resize(used);
        return;
      }
    }
    while (p < end && is_blank(*p)) ++p;
    if (p < end && *p != '\n' && *p != '\r') {
      ch.error = {ChunkError::kTooMany, p, ch.frames, channels};
      out.resize(used);
      return;
    }
    used += C;
    ++ch.frames;
  }
  out.resize(used);
}

// Line and column (1-based) of `pos`; only called on the error path.
std::pair<int, int> line_col(const char* begin, const char* pos) {
  int line = 1;
  const char* ls = begin;
  for (const char* p = begin; p < pos; ++p) {
    if (*p == '\n' || (*p == '\r' && (p + 1 >= pos || p[1] != '\n'))) {
      ++line;
      ls = p + 1;
    }
  }
  return {line, static_cast<int>(pos - ls) + 1};
}

// Joint and channel of value `v` of a frame, for messages.
std::string value_ref(const BvhDocument& d, int v) {
  for (const auto& j : d.joints)
    if (v >= j.first_channel && v < j.first_channel + j.channels.count)
      return "joint '" + j.name + "' " + std::string(channel_name(j.channels[v - j.first_channel]));
  return "no joint";
}

// Long: the MOTION block's hot path: the frame-count check, the split into chunks over threads and
// the per-chunk number scanner share one set of cursors and error positions.
Status parse_motion_data(Cursor& c, BvhDocument& d, const BvhReadOptions& opt, int frames_line, std::vector<std::string>* warnings) {
  // Skip the rest of the Frame Time line.
  if (!c.at_end()) c.newline();
  const char* ms = c.pos();
  const char* me = c.end();
  const int C = d.num_channels;
  if (C == 0) {
    // Without channels the frame count is backed by no data at all: a huge one is a broken
    // header, and would only cost memory downstream.
    // The limit counts joint-frames (what a clip of this file holds), so a wide skeleton cannot
    // turn a small file into gigabytes either.
    constexpr long long kMostEmpty = 1000000;
    const long long joints = std::max<long long>(1, static_cast<long long>(d.joints.size()));
    if (static_cast<long long>(d.num_frames) * joints > kMostEmpty)
      return c.error_at("'Frames: " + std::to_string(d.num_frames) + "' without any channels: the hierarchy declares no motion data (at most " +
                            std::to_string(kMostEmpty / joints) + " empty frames are accepted for " + std::to_string(joints) + " joint(s))",
                        frames_line, 1);
    const char* p = ms;
    while (p < me && is_space_or_eol(*p)) ++p;
    if (p < me) {
      auto [l, col] = line_col(c.begin(), p);
      return c.error_at("expected no motion values: the hierarchy declares no channels", l, col);
    }
    return Ok{};
  }

  int threads = worker_threads(opt.threads);
  const std::size_t len = static_cast<std::size_t>(me - ms);
  constexpr std::size_t kMinChunk = 1u << 20;  // below ~1 MB a thread costs more than it saves
  threads = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(std::min(threads, 16)), std::max<std::size_t>(1, len / kMinChunk)));
  std::vector<Chunk> chunks(static_cast<std::size_t>(threads));
  const char* at = ms;
  for (int t = 0; t < threads; ++t) {
    Chunk& ch = chunks[t];
    ch.begin = at;
    if (t == threads - 1) {
      ch.end = me;
    } else {
      const char* target = ms + len * static_cast<std::size_t>(t + 1) / static_cast<std::size_t>(threads);
      if (target < at) target = at;
      const void* nl = std::memchr(target, '\n', static_cast<std::size_t>(me - target));
      ch.end = nl ? static_cast<const char*>(nl) + 1 : me;
    }
    at = ch.end;
  }
  // Chunk 0 fills d.values directly (sized from the header); the others fill their own buffers.
  // The header's frame count is a claim, not a fact: never allocate more frames than the bytes
  // left could hold (each value takes at least a digit and a separator).
  const std::size_t most = len / (2 * static_cast<std::size_t>(C)) + 1;
  d.values.assign(std::min(static_cast<std::size_t>(d.num_frames), most) * static_cast<std::size_t>(C), 0.0);
  // Chunk 0 (the calling thread's) parses into d.values, the others into their own buffers.
  parallel_for(0, threads, 1, threads, [&](long long t0, long long t1) {
    for (long long t = t0; t < t1; ++t) {
      Chunk& ch = chunks[t];
      if (t == 0) {
        parse_chunk(ch, C, d.values);
      } else {
        ch.values.resize(static_cast<std::size_t>(ch.end - ch.begin) / 8 + 64);
        parse_chunk(ch, C, ch.values);
      }
    }
  });
  long long before = 0;
  for (const Chunk& ch : chunks) {
    if (ch.error.kind != ChunkError::kNone) {
      auto [l, col] = line_col(c.begin(), ch.error.pos);
      const long long frame = before + ch.error.frame;
      std::string m = "frame " + std::to_string(frame + 1) + ": ";
      switch (ch.error.kind) {
        case ChunkError::kTooFew:
          m += "expected " + std::to_string(C) + " values, found " + std::to_string(ch.error.value) + " (missing " + value_ref(d, ch.error.value) + ")";
          break;
        case ChunkError::kTooMany:
          m += "expected " + std::to_string(C) + " values (the hierarchy's channel count), found more";
          break;
        default: {
          Cursor probe(std::string_view(ch.error.pos, static_cast<std::size_t>(me - ch.error.pos)), "");
          m += "expected a number for " + value_ref(d, ch.error.value) + " (value " + std::to_string(ch.error.value + 1) + " of " + std::to_string(C) +
              "), found " + show(probe.word());
        }
      }
      return c.error_at(m, l, col);
    }
    before += ch.frames;
  }
  for (std::size_t t = 1; t < chunks.size(); ++t) {
    d.values.resize(static_cast<std::size_t>(chunks[0].frames) * static_cast<std::size_t>(C));
    chunks[0].frames += chunks[t].frames;
    d.values.insert(d.values.end(), chunks[t].values.begin(), chunks[t].values.end());
    BigVector<double>().swap(chunks[t].values);
  }
  const long long found = before;
  if (found != d.num_frames) {
    const std::string m =
        "frame count mismatch: 'Frames:' says " + std::to_string(d.num_frames) + " but the motion section has " + std::to_string(found) + " data lines";
    if (!opt.accept_frame_count_mismatch)
      return c.error_at(m + " (--accept-frame-count-mismatch reads the " + std::to_string(found) + " lines there are, with a warning)", frames_line, 1);
    if (warnings) warnings->push_back(Error(m, std::string(c.file()), frames_line).to_string() + "; using " + std::to_string(found));
    if (found > 2000000000LL) return c.error_at("too many frames", frames_line, 1);
    d.num_frames = static_cast<int>(found);
  }
  d.values.resize(static_cast<std::size_t>(d.num_frames) * static_cast<std::size_t>(C));
  d.values.shrink_to_fit();
  return Ok{};
}

}  // namespace

// ---- 5. entry points ------------------------------------------------------------------------------
Result<BvhDocument> parse_bvh(std::string_view text, std::string_view file_name, const BvhReadOptions& options, std::vector<std::string>* warnings) {
  Cursor c(text, file_name);
  BvhDocument d;
  HierarchyParser h(c, d);
  if (auto s = h.parse(); !s) return s.error();
  c.skip_space();
  const int frames_line = c.line();
  if (auto s = parse_motion_header(c, d); !s) return s.error();
  if (auto s = parse_motion_data(c, d, options, frames_line, warnings); !s) return s.error();
  return d;
}

Result<BvhDocument> read_bvh(const std::string& path, const BvhReadOptions& options, std::vector<std::string>* warnings) {
  auto file = MappedFile::open(path);
  if (!file) return file.error();
  if (file->text().empty()) return Error{"the file is empty: expected HIERARCHY", path, 1, 1};
  return parse_bvh(file->text(), path, options, warnings);
}

}  // namespace segue
