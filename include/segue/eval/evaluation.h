#pragma once
// `segue eval`: published metrics for a database and clips it was not built from
// (docs/evaluation.md gives each definition and its source, and the results on Bandai):
//   in-betweening      LAFAN1's L2Q, L2P and NPSS (eval/inbetween.h), beside its baselines;
//   foot skating ratio the share of foot-frames where a foot is below 5 cm in two consecutive
//                      frames and moves faster than 0.5 m/s on the ground (as motion-generation
//                      papers count it), for the held-out capture itself and each synthesis mode;
//   responsiveness     the delay from a requested heading change to the path's turn (Agrawal et
//                      al. 2024 measure it for their controller): seconds until the root's travel
//                      (over the last 1/3 s) is within 20 degrees of the request, for graph
//                      steering and matching, per size of turn;
//   joins              the report's discontinuity (1.0: the joined clips' own 1% most abrupt)
//                      over every join, p50/p90/p99/max, and locked-foot skate (cm per contact frame).
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "segue/base/error.h"
#include "segue/clip/clip.h"
#include "segue/database/database.h"
#include "segue/eval/inbetween.h"

namespace segue {

struct EvalOptions {
  InbetweenOptions inbetween;
  bool run_inbetween = true;
  int walks = 10;                      // random walks (seeds 1..walks)
  double walk_seconds = 60;            // each
  std::vector<double> turns{90, 180};  // degrees, responsiveness
};

struct FootSkating {
  std::string source;  // "held-out capture", "random", "steer", "match"
  double ratio = 0;
  long long foot_frames = 0;
};
struct Responsiveness {
  std::string mode;
  double turn_deg = 0;
  int requests = 0;
  double delay_s = 0;  // mean
  double delay_max_s = 0;
};
struct JoinStats {
  std::string mode;
  int joins = 0;
  double p50 = 0, p90 = 0, p99 = 0, max = 0;
  double skate_cm = 0;  // mean locked-foot skate per contact frame
};
struct EvalReport {
  int held_out_clips = 0, held_out_frames = 0;
  std::vector<InbetweenScore> inbetween;
  std::vector<FootSkating> skating;
  std::vector<Responsiveness> response;
  std::vector<JoinStats> joins;
};

// Motion files onto the database's skeleton as its build put its clips there (through its
// definition; without one, files of its own skeleton only). Errors name the file.
Result<std::vector<Clip>> load_held_out(const MotionDatabase& db, const std::vector<std::string>& files);

// Shares of foot-frames skating (see above); feet are LeftFoot/RightFoot (or their toes, the lower).
FootSkating foot_skating_ratio(const Skeleton& skeleton, std::span<const Clip> clips, double height_m = 0.05, double speed_m_s = 0.5);

Result<EvalReport> evaluate(const MotionDatabase& db, std::span<const Clip> held_out, const EvalOptions& options = {});

nlohmann::json eval_to_json(const EvalReport& report);
std::string eval_to_text(const EvalReport& report);  // the tables `segue eval` prints

}  // namespace segue
