#include "segue/synth/ground.h"

#include <cmath>

#include "segue/clip/units.h"

#include <cmath>

#include "segue/clip/heading.h"
#include "segue/database/tags.h"

namespace segue {

Ground compose(const Ground& a, const Ground& b) {
  const double c = std::cos(a.yaw), s = std::sin(a.yaw);
  return {a.yaw + b.yaw, a.x + c * b.x + s * b.z, a.z - s * b.x + c * b.z};
}
Ground inverse(const Ground& a) {
  const double c = std::cos(-a.yaw), s = std::sin(-a.yaw);
  return {-a.yaw, -(c * a.x + s * a.z), -(-s * a.x + c * a.z)};
}
Vec3 apply(const Ground& m, const Vec3& p) {
  const double c = std::cos(m.yaw), s = std::sin(m.yaw);
  return {m.x + c * p.x + s * p.z, p.y, m.z - s * p.x + c * p.z};
}

Ground rotation_about(double x, double z, double yaw) { return compose(Ground{0, x, z}, compose(Ground{yaw, 0, 0}, Ground{0, -x, -z})); }

Result<DatabaseRows> DatabaseRows::limited(const MotionDatabase& db, const TagLimits& limits) {
  DatabaseRows r(db);
  if (!db.tags.empty()) {
    auto rules = frame_rules(db);
    if (!rules.empty()) r.rules_ = std::make_shared<const std::vector<std::uint8_t>>(std::move(rules));
  }
  if (!limits.tags.empty()) {
    auto on = frames_with_tags(db, limits.tags);
    if (!on) return on.error();
    std::string what = "tagged ";
    for (std::size_t k = 0; k < limits.tags.size(); ++k) what += (k ? (k + 1 == limits.tags.size() ? " or " : ", ") : "") + limits.tags[k];
    auto comp = component_within(db, *on, what);
    if (!comp) return comp.error();
    r.component_ = std::make_shared<const std::vector<int>>(std::move(comp).value());
  }
  if (!limits.costs.empty()) {
    auto c = row_cost_factors(db, limits.costs);
    if (!c) return c.error();
    r.cost_ = std::make_shared<const std::vector<float>>(std::move(c).value());
  }
  return r;
}

Result<int> DatabaseRows::start_row(const std::string& clip, int f, bool with_tags, const std::string& who) const {
  const int c = find_clip(db_->info.clips, clip);
  if (c < 0) return Error(who + ": " + unknown_clip(db_->info.clips, clip).message);
  if (f < 0 || f >= frames(c)) return Error(who + ": clip '" + clip + "' has frames 0.." + std::to_string(frames(c) - 1));
  const int row = first(c) + f;
  if (excluded(row)) return Error(who + ": frame " + std::to_string(f) + " of clip '" + clip + "' is tagged exclude (never played)");
  if (with_tags && !in_scc(row))
    return Error(who + ": frame " + std::to_string(f) + " of clip '" + clip + "' is outside the frames the tags allow and their loops");
  return row;
}

int DatabaseRows::start_near_speed(double want, const std::function<bool(int)>& allowed) const {
  const double unit = standard_metres_per_unit(db_->skeleton);
  int best = -1;
  double best_gap = 0;
  for (int c = 0; c < static_cast<int>(db_->clips.size()); ++c) {
    int first_allowed = -1, steps = 0;
    double travel = 0;
    for (int r = first(c); r < first(c) + frames(c); ++r) {
      if (!allowed(r)) continue;
      if (first_allowed < 0) first_allowed = r;
      if (r + 1 < first(c) + frames(c) && allowed(r + 1)) {
        const Vec3 a = db_->clips[c].translation(r - first(c), 0), b = db_->clips[c].translation(r + 1 - first(c), 0);
        travel += std::hypot(b.x - a.x, b.z - a.z);
        ++steps;
      }
    }
    if (first_allowed < 0) continue;
    const double speed = steps > 0 ? travel * unit / (steps * db_->clips[c].frame_time()) : 0;
    const double gap = std::abs(speed - want);
    if (best < 0 || gap < best_gap) best = first_allowed, best_gap = gap;
  }
  return best;
}

Ground DatabaseRows::ground(int row) const {
  const Clip& c = clip(row);
  const int f = frame(row);
  const Vec3 p = c.translation(f, 0);
  return {heading_of(c.rotation(f, 0)), p.x, p.z};
}

Ground DatabaseRows::ground_after(int row) const {
  if (next_in_clip(row)) return ground(row + 1);
  if (row - 1 >= 0 && clip_of(row - 1) == clip_of(row)) return compose(ground(row), compose(inverse(ground(row - 1)), ground(row)));
  return ground(row);
}

}  // namespace segue
