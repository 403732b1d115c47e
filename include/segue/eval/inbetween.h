#pragma once
// Motion in-betweening scored as in the LAFAN1 benchmark (Harvey et al. 2020, "Robust Motion
// In-betweening", and its published benchmark code): windows of held-out clips every `stride`
// frames; `past` seed frames, then a gap of `gap` frames to fill, then the target (the first of
// `future` frames). Each window is turned and moved so its last seed frame stands at the origin
// facing +Z ("unify facing"), then scored over the gap's frames:
//   L2Q   mean over frames of the L2 norm of the global quaternions' difference (all joints' w, x,
//         y, z; each predicted quaternion on the ground truth's hemisphere);
//   L2P   the same over global positions, each coordinate normalized by the mean and standard
//         deviation of that joint coordinate over the database's own windows (LAFAN1's x_mean,
//         x_std over its training set);
//   NPSS  normalized power spectrum similarity (Gopalakrishnan et al. 2019) of the global
//         quaternions over the gap: per joint value the earth mover's distance between the
//         cumulative normalized power spectra (real part of the DFT, squared), averaged over every
//         window and value weighted by the ground truth's power.
// Methods, on the same windows: zero-velocity (the last seed frame held), interpolation (root
// lerp, local slerp, from the last seed frame to the target), and two from the database:
//   graph     a beam search over the motion graph (play on, or jump at a transition, in steps of
//             5 frames) from the 16 frames that best match the last seed frame (the matching
//             features, the trajectory toward the target) to the path whose end best fits the
//             target (root, heading, feet and hips), joined by the stream's inertialization;
//   matching  the one best-matching frame, played on.
// Both start from their window's seed frames by inertialization (offsets from their last frame decaying with a
// 0.1 s half-life) and reach the target exactly (its remaining offset spread over the gap by a
// smoothstep).
#include <span>
#include <string>
#include <vector>

#include "segue/base/error.h"
#include "segue/clip/clip.h"
#include "segue/database/database.h"

namespace segue {

struct InbetweenOptions {
  int past = 10, future = 10, stride = 20;  // LAFAN1's: 10 seed frames, the target the first of 10, windows every 20
  std::vector<int> gaps{5, 15, 30, 45};
  int starts = 16, beam = 32, step = 5, options = 8;  // the graph search
};

struct InbetweenScore {
  std::string method;  // zero-velocity, interpolation, graph, matching
  int gap = 0, windows = 0;
  double l2q = 0, l2p = 0, npss = 0;
};

// `held_out`: clips on the database's skeleton at its frame time, not among its clips. Errors:
// no window fits (clips shorter than past + the largest gap + future), the database without
// matching features, clips of another skeleton. Cost: per window and gap a beam search of
// starts x beam x (options + 1) nodes per step, and one FK pass per predicted frame.
Result<std::vector<InbetweenScore>> evaluate_inbetweening(const MotionDatabase& db, std::span<const Clip> held_out, const InbetweenOptions& options = {});

// Normalized power spectrum similarity of two batches of series, each windows x frames x values
// (row-major, `frames` and `values` per window); lower is closer, 0 for identical spectra.
double npss(std::span<const double> truth, std::span<const double> prediction, int windows, int frames, int values);

}  // namespace segue
