#pragma once
// Annotations: tags on frame ranges of a database's clips, stored in the database (table tags).
//
// Two tags are rules of the graph, applied whenever it is pruned (build, add, prune, tag):
//   exclude   never played: no transition leaves or lands in the range, and its frames are
//             outside every strongly connected component, so a walk leaves the clip before
//             playing into it;
//   no-enter  no transition lands in the range (playing into it from the frame before is fine:
//             the end of a motion that must not be started in the middle).
// Any other tag (walk, run, "take 3") marks frames for synthesis: --tags walk,run keeps a random
// walk, steering or a path inside the frames carrying one of them and their largest strongly
// connected part; a cost factor per tag makes entering its frames rarer (tag_weight).
//
// At build and add, a sidecar beside a motion file is read: for walk.bvh, walk.tags.json:
//   {"tags": [{"frames": [0, 40], "tag": "exclude"}, {"frames": [41, 239], "tag": "walk"}]}
// Frames are 0-based and inclusive, in the file's own frames.
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "segue/base/error.h"
#include "segue/database/database.h"

namespace segue {

inline constexpr const char* kExcludeTag = "exclude";
inline constexpr const char* kNoEnterTag = "no-enter";

// A tag is 1..64 characters of letters, digits, '_', '-', '.' and ' ' (not starting with a space).
Status check_tag(const std::string& tag);

// The sidecar of a motion file (its stem + ".tags.json" in the same folder): an empty list when
// there is none; an error naming the file, line and column when it is not valid.
Result<std::vector<TagRange>> read_tag_sidecar(const std::string& motion_path, const std::string& clip, int frames);

// The tags stored in a database, by clip and first frame.
Result<std::vector<TagRange>> read_tags(const std::string& db_path);

// Adds `range` to the database's tags (or, with `remove`, takes that tag off those frames, cutting
// ranges that overlap), then prunes the graph again from the stored candidates and replaces the
// file atomically. Errors: unknown clip (with the closest names), frames out of range, a bad tag.
Result<DatabaseInfo> tag_database(const std::string& db_path, const TagRange& range, bool remove = false);
// Several ranges (of any clips and tags) in one change: one prune and one write.
Result<DatabaseInfo> tag_database(const std::string& db_path, std::span<const TagRange> ranges, bool remove = false);

// Per row: kNeverPlay for frames tagged exclude, kNoEnter for frames tagged no-enter (graph/transitions.h).
std::vector<std::uint8_t> frame_rules(const MotionDatabase& db);

// Per row, 1 for frames that carry any of `tags` (and are not excluded). Errors: a tag no frame carries
// (naming the tags the database has).
Result<std::vector<std::uint8_t>> frames_with_tags(const MotionDatabase& db, std::span<const std::string> tags);

// The largest strongly connected component of the database's graph restricted to `allowed` rows
// (per row 0 inside, -1 outside: MotionDatabase::component's form). Error when it holds no cycle.
Result<std::vector<int>> component_within(const MotionDatabase& db, std::span<const std::uint8_t> allowed, const std::string& what);

// Per row, the factor a transition landing there divides its probability by: the largest factor
// among the row's tags in `costs` (1 when none). Errors: a tag no frame carries, a factor <= 0.
Result<std::vector<float>> row_cost_factors(const MotionDatabase& db, const std::map<std::string, double>& costs);

}  // namespace segue
