#include "segue/database/tags.h"

// Annotations: the tag name rule, sidecar files, and the per-row views synthesis uses. Writing
// tags into a database (tag_database) is in database.cpp, beside prune, whose pipeline it shares.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

#include <nlohmann/json.hpp>

#include "detail/format.h"
#include "segue/base/file.h"
#include "segue/base/suggest.h"

namespace segue {

namespace fs = std::filesystem;

Status check_tag(const std::string& tag) {
  if (tag.empty() || tag.size() > 64) return Error("a tag must be 1 to 64 characters, not " + std::to_string(tag.size()));
  if (tag.front() == ' ') return Error("a tag must not start with a space");
  for (const char c : tag)
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-' || c == '.' || c == ' '))
      return Error("tag '" + tag + "': only letters, digits, '_', '-', '.' and spaces");
  return Ok{};
}

Result<std::vector<TagRange>> read_tag_sidecar(const std::string& motion_path, const std::string& clip, int frames) {
  const fs::path m(motion_path);
  const std::string path = (m.parent_path() / (m.stem().string() + ".tags.json")).string();
  std::error_code ec;
  if (!fs::exists(path, ec)) return std::vector<TagRange>{};
  auto text = read_text_file(path);
  if (!text) return text.error();
  const char* shape = "{\"tags\": [{\"frames\": [first, last], \"tag\": \"name\"}, ...]}";
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(*text);
  } catch (const nlohmann::json::parse_error& e) {
    return error_at_offset(std::string("not JSON (expected ") + shape + ")", path, *text, e.byte > 0 ? e.byte - 1 : 0);
  } catch (const nlohmann::json::exception& e) {
    return Error(std::string("not usable JSON (") + e.what() + ")", path);
  }
  if (!j.is_object() || !j.contains("tags") || !j["tags"].is_array()) return Error(std::string("expected ") + shape, path);
  std::vector<TagRange> out;
  for (std::size_t k = 0; k < j["tags"].size(); ++k) {
    const nlohmann::json& e = j["tags"][k];
    const std::string at = "tags[" + std::to_string(k) + "]: ";
    if (!e.is_object() || !e.contains("frames") || !e.contains("tag") || !e["tag"].is_string() || !e["frames"].is_array() || e["frames"].size() != 2)
      return Error(at + "expected {\"frames\": [first, last], \"tag\": \"name\"}", path);
    int ab[2] = {0, 0};
    for (int i = 0; i < 2; ++i) {
      const nlohmann::json& v = e["frames"][i];
      const double d = v.is_number() ? v.get<double>() : -1;
      if (!std::isfinite(d) || d < 0 || d >= 2147483648.0 || std::floor(d) != d) return Error(at + "frames must be whole numbers from 0", path);
      ab[i] = static_cast<int>(d);
    }
    if (ab[1] < ab[0] || ab[1] >= frames)
      return Error(at + "frames " + std::to_string(ab[0]) + ".." + std::to_string(ab[1]) + " are not in " + m.filename().string() + " (frames 0.." +
                       std::to_string(frames - 1) + ")",
                   path);
    const std::string tag = e["tag"].get<std::string>();
    if (auto s = check_tag(tag); !s) return Error(at + s.error().message, path);
    out.push_back({clip, ab[0], ab[1], tag});
  }
  return out;
}

Result<std::vector<TagRange>> read_tags(const std::string& db_path) {
  // The clips and tags tables only: no poses or transitions are read.
  detail::Db d;
  if (auto s = detail::open_snapshot(d, db_path); !s) return s.error();
  if (auto meta = detail::read_meta(d); !meta) return meta.error();
  auto rows = detail::read_clip_rows(d, db_path);
  if (!rows) return rows.error();
  return detail::read_tag_rows(d, db_path, *rows);
}

std::vector<std::uint8_t> frame_rules(const MotionDatabase& db) { return detail::rules_of(db.tags, db.info.clips, db.info.clip_first_row, db.info.frames); }

namespace {
// Per row, whether it carries `tag`.
void mark(const MotionDatabase& db, const std::string& tag, std::vector<std::uint8_t>& out, bool& any) {
  for (const TagRange& t : db.tags) {
    if (t.tag != tag) continue;
    const int c = find_clip(db.info.clips, t.clip);
    if (c < 0) continue;
    const int base = db.info.clip_first_row[c];
    for (int f = t.first; f <= t.last; ++f) out[base + f] = 1;
    any = true;
  }
}
std::vector<std::string> tag_names(const MotionDatabase& db) {
  std::set<std::string> s;
  for (const TagRange& t : db.tags) s.insert(t.tag);
  return {s.begin(), s.end()};
}
Error unknown_tag(const MotionDatabase& db, const std::string& tag) {
  const std::vector<std::string> names = tag_names(db);
  return Error("no frame of the database has the tag '" + tag + "'" +
               (names.empty()                          ? std::string(" (it has no tags: segue tag DB --clip C --frames A:B --tag T adds them)")
                    : did_you_mean(tag, names).empty() ? " (its tags: " + name_list(names) + ")"
                                                       : did_you_mean(tag, names)));
}
}  // namespace

Result<std::vector<std::uint8_t>> frames_with_tags(const MotionDatabase& db, std::span<const std::string> tags) {
  std::vector<std::uint8_t> out(static_cast<std::size_t>(db.info.frames), 0);
  for (const std::string& tag : tags) {
    bool any = false;
    mark(db, tag, out, any);
    if (!any) return unknown_tag(db, tag);
  }
  const std::vector<std::uint8_t> rules = frame_rules(db);
  for (std::size_t r = 0; r < rules.size(); ++r)
    if (rules[r] & kNeverPlay) out[r] = 0;
  return out;
}

Result<std::vector<int>> component_within(const MotionDatabase& db, std::span<const std::uint8_t> allowed, const std::string& what) {
  FrameFeatures layout;
  layout.num_frames = db.info.frames;
  layout.clip_start = db.info.clip_first_row;
  layout.clip_start.push_back(db.info.frames);
  int size = 0;
  std::vector<int> comp = largest_component(layout, db.transitions, &size, allowed);
  // Frames outside the database's own component never take part (they were pruned as dead ends).
  if (!db.component.empty())
    for (std::size_t r = 0; r < comp.size(); ++r)
      if (db.component[r] != 0) comp[r] = -1;
  if (size == 0 || std::find(comp.begin(), comp.end(), 0) == comp.end())
    return Error("the frames " + what + " hold no loop of transitions a motion could stay inside (tag more frames, or lower the threshold)");
  return comp;
}

Result<std::vector<float>> row_cost_factors(const MotionDatabase& db, const std::map<std::string, double>& costs) {
  std::vector<float> out(static_cast<std::size_t>(db.info.frames), 1.0f);
  for (const auto& [tag, factor] : costs) {
    if (!(factor > 0 && std::isfinite(factor))) return Error("the cost factor of tag '" + tag + "' must be a positive number");
    std::vector<std::uint8_t> on(out.size(), 0);
    bool any = false;
    mark(db, tag, on, any);
    if (!any) return unknown_tag(db, tag);
    for (std::size_t r = 0; r < out.size(); ++r)
      if (on[r]) out[r] = std::max(out[r], static_cast<float>(factor));
  }
  return out;
}

}  // namespace segue
