#pragma once
// Pose clusters: the higher layer of Lee et al. 2002 (section 4). Frames are grouped by pose so
// that the options at a frame can be offered as a few distinct actions (database/clusters.h
// groups them by the clusters they lead through) and a search can branch per action instead of
// per transition.
//
// Clustering: k-means (k-means++ seeding, Lloyd iterations, fixed seed: the same features give
// the same clusters) in the embedding whose squared Euclidean distance approximates the frame
// distance D of graph/distance.h: per frame sqrt(w_h) * u * y, sqrt(w_k) * q_k (4 numbers per
// joint, hemisphere w >= 0; |q_i - q_j|^2 is about the squared half-angle for near poses),
// sqrt(nu) * u * v and sqrt(nu * w_k) * w_k. Cost O(frames x clusters x dims x iterations)
// (segue_bench_graph, bm_cluster_poses, measures it; docs/design_figures.md).
#include <cstdint>
#include <vector>

#include "segue/graph/features.h"

namespace segue {

struct ClusterOptions {
  int clusters = 0;     // 0: clamp(round(sqrt(frames / 32)), 2, 32): 20 for the 13k Bandai frames
  int iterations = 16;  // Lloyd iterations at most (stops when no frame changes cluster)
  std::uint64_t seed = 1;
  int threads = 0;  // 0: all cores
};

struct PoseClusters {
  int count = 0;
  std::vector<int> of;    // per frame: its cluster, 0..count-1
  std::vector<int> size;  // per cluster
  int iterations = 0;     // Lloyd iterations run
};

// The number of clusters the options ask for `frames` frames.
int cluster_count(const ClusterOptions& options, int frames);
PoseClusters cluster_poses(const FrameFeatures& features, const ClusterOptions& options = {});

// Agreement of clusters with labels (per frame, e.g. the kind of motion of its clip):
// purity (the share of frames in their cluster's majority label) and the adjusted Rand index
// (Hubert and Arabie 1985: 0 for chance, 1 for identical partitions).
struct ClusterAgreement {
  double purity = 0, adjusted_rand = 0;
};
ClusterAgreement cluster_agreement(const std::vector<int>& clusters, const std::vector<int>& labels);

}  // namespace segue
