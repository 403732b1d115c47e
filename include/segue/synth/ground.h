#pragma once
// Root placement on the ground: the relative coordinate system of synthesis. A frame's root
// "ground" is its horizontal position (x, z) and heading (yaw about +Y); a new segment is placed by
// the rigid motion of the plane that carries its first frame's ground onto where the motion is.
// Height and tilt are never touched. Units are the database's length unit; yaw in radians with
// the convention of quat_from_axis_index(1, yaw) (math/quat.h): (x, z) -> (x cos + z sin, -x sin + z cos).
#include <functional>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "segue/base/error.h"
#include "segue/database/database.h"
#include "segue/math/vec3.h"

namespace segue {

struct Ground {
  double yaw = 0, x = 0, z = 0;
};

Ground compose(const Ground& a, const Ground& b);  // a after b
Ground inverse(const Ground& a);
Vec3 apply(const Ground& m, const Vec3& p);  // y kept
// The rotation by `yaw` about the vertical line through (x, z).
Ground rotation_about(double x, double z, double yaw);

// Row-level queries on a database's concatenated frames (row = clip_first_row + frame).
// Which frames a motion may use (database/tags.h): none of an excluded range; with `tags`, only frames
// carrying one of them, inside their largest strongly connected part; `costs` (tag -> factor)
// divide the probability of transitions landing in a tag's frames.
struct TagLimits {
  std::vector<std::string> tags;
  std::map<std::string, double> costs;
};

// A person's usual walking speed, metres per second: what a start fits when nothing asks otherwise.
inline constexpr double kWalkingSpeed = 1.3;

class DatabaseRows {
 public:
  explicit DatabaseRows(const MotionDatabase& db) : db_(&db) {}
  // Rows limited by tags. Errors: a tag no frame carries, tagged frames without a loop, a factor <= 0.
  static Result<DatabaseRows> limited(const MotionDatabase& db, const TagLimits& limits);
  const MotionDatabase& db() const { return *db_; }
  int clip_of(int row) const { return db_->clip_of(row); }
  int first(int clip) const { return db_->info.clip_first_row[clip]; }
  int frames(int clip) const { return db_->info.clip_frames[clip]; }
  int frame(int row) const { return row - first(clip_of(row)); }
  const Clip& clip(int row) const { return db_->clips[clip_of(row)]; }
  bool next_in_clip(int row) const { return row + 1 < db_->info.frames && clip_of(row + 1) == clip_of(row); }
  // In the largest strongly connected component (true for every row of an unpruned database), or
  // with tags, in the tagged frames' own.
  bool in_scc(int row) const {
    const std::vector<int>& c = component_ ? *component_ : db_->component;
    return c.empty() || c[row] == 0;
  }
  // A transition landing at `row` counts with probability P / cost(row) (1 without cost factors).
  double cost(int row) const { return cost_ ? static_cast<double>((*cost_)[row]) : 1.0; }
  // Never to be played (tagged exclude).
  bool excluded(int row) const { return rules_ && ((*rules_)[row] & kNeverPlay) != 0; }
  // Whether a walk may play on from `row` to row + 1: same clip, and not leaving the component
  // (a row outside it walks on into it).
  bool can_play_on(int row) const { return next_in_clip(row) && (in_scc(row + 1) || !in_scc(row)); }
  Ground ground(int row) const;
  // Where the root would be one frame after `row`, also past the clip's end (extrapolated).
  Ground ground_after(int row) const;
  // The row of frame `frame` of clip `clip`, for a controller to start at (`who` starts messages).
  // Errors: an unknown clip, a frame outside it, a frame tagged exclude, and with tags a frame
  // outside the frames they allow and their loops.
  Result<int> start_row(const std::string& clip, int frame, bool with_tags, const std::string& who) const;
  // Where a motion starts when no clip is asked for: the first row `allowed` of the clip whose
  // mean speed on the ground (metres per second, over its allowed rows) is nearest
  // `metres_per_second`, so a walk starts walking and a run running (the alphabetically first
  // clip, a dash on Bandai, started everything before). -1 when no row is allowed.
  int start_near_speed(double metres_per_second, const std::function<bool(int)>& allowed) const;
  // The placement that continues a segment placed by `m` at `from` with a jump to `to`.
  Ground jump(const Ground& m, int from, int to) const { return compose(compose(m, ground_after(from)), inverse(ground(to))); }

 private:
  const MotionDatabase* db_;
  // Shared: the rows are copied into streams and searches.
  std::shared_ptr<const std::vector<int>> component_;
  std::shared_ptr<const std::vector<float>> cost_;
  std::shared_ptr<const std::vector<std::uint8_t>> rules_;
};

}  // namespace segue
