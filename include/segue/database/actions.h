#pragma once
// The options at a frame as a few distinct actions: Lee et al. 2002's cluster tree, cut to what a
// choice interface and a search need. Every option (playing on, and each transition leaving the
// frame) is followed forward by playing on for `seconds`, and named by the pose clusters
// (graph/clusters.h) it passes through, sampled at `samples` evenly spaced moments (repeats of a
// cluster merged). Options with the same cluster path are one action; its representative is its
// most probable option. Two walks at the same phase are one action, a walk and a run two.
#include <vector>

#include "segue/database/database.h"

namespace segue {

inline constexpr int kPlayOn = -1;  // an option that is no jump: play on in the clip

struct Action {
  std::vector<int> path;            // clusters passed through, in order
  std::vector<int> targets;         // rows it lands at (kPlayOn: the next frame), best first
  std::vector<double> probability;  // per target (playing on counts as 1)
  int representative() const { return targets.front(); }
};

struct ActionOptions {
  double seconds = 1.0;        // how far each option is followed
  int samples = 2;             // cluster samples over that time (after the landing frame)
  double min_probability = 0;  // transitions below this are not options
};

// The clusters playing on from `row` passes through (its own first), as actions_at names an option
// landing at `row`.
std::vector<int> cluster_path(const MotionDatabase& db, int row, const ActionOptions& options = {});

// Actions at `row`, most probable representative first. Transitions into frames outside the
// largest component, or excluded, are not options. Needs the database's clusters (schema 3).
std::vector<Action> actions_at(const MotionDatabase& db, int row, const ActionOptions& options = {});

// Over every frame of the component that has at least one transition: the mean number of
// options (transitions + playing on) and of actions.
struct ActionCounts {
  double options = 0, actions = 0;
  int frames = 0;
  int most_options = 0, most_actions = 0;
};
ActionCounts count_actions(const MotionDatabase& db, const ActionOptions& options = {});

}  // namespace segue
