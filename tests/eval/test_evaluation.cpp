#include "segue/eval/evaluation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "segue/clip/units.h"
#include "segue/clip/fk.h"
#include "segue/eval/inbetween.h"
#include "segue/retarget/definition.h"
#include "test_util.h"

using namespace segue;

namespace {
// Bandai Namco dataset-2: clips numbered 5, 10, ... held out, the rest built (once per process).
struct Split {
  MotionDatabase db;
  std::vector<Clip> held_out;
};
const Split* bandai_split() {
  static const std::optional<Split> s = []() -> std::optional<Split> {
    std::vector<std::string> train, held;
    for (const std::string& f : test::bandai_dataset2()) {
      const std::string stem = std::filesystem::path(f).stem().string();
      const int n = std::atoi(stem.substr(stem.rfind('_') + 1).c_str());
      (n % 5 == 0 ? held : train).push_back(f);
    }
    if (train.empty()) return std::nullopt;
    const std::string path = test::temp_path("segue_eval_bandai.sqlite");
    if (!build_database(path, train).ok()) std::abort();
    Split out{std::move(load_database(path)).value(), {}};
    auto h = load_held_out(out.db, held);
    if (!h.ok()) std::abort();
    out.held_out = std::move(h).value();
    return out;
  }();
  return s ? &*s : nullptr;
}
}  // namespace

// NPSS is 0 for identical series and grows with a spectrum that differs (Gopalakrishnan et al.).
TEST(Evaluation, NpssIsZeroForIdenticalSeriesAndGrowsWithDifference) {
  const int W = 2, T = 16, D = 3;
  std::vector<double> a(W * T * D), b(a.size()), c(a.size());
  for (int w = 0; w < W; ++w)
    for (int t = 0; t < T; ++t)
      for (int d = 0; d < D; ++d) {
        const std::size_t i = static_cast<std::size_t>((w * T + t) * D + d);
        a[i] = std::sin(0.4 * t + d) + 0.1 * w;
        b[i] = std::sin(0.4 * t + d + 0.05) + 0.1 * w;  // a little shifted
        c[i] = std::sin(1.9 * t + d) + 0.1 * w;         // another frequency
      }
  EXPECT_NEAR(npss(a, a, W, T, D), 0.0, 1e-12);
  const double near = npss(a, b, W, T, D), far = npss(a, c, W, T, D);
  EXPECT_GT(near, 0.0);
  EXPECT_GT(far, 3 * near);
}

// A foot that slides at 1 m/s on the floor skates in every frame; one that stands still never.
TEST(Evaluation, FootSkatingCountsSlidingFeetOnTheFloor) {
  auto def = find_definition("humanoid");
  ASSERT_TRUE(def.ok());
  const Skeleton sk = def->skeleton();
  const double u = standard_metres_per_unit(sk);
  Clip still(sk.num_joints(), 30, 1.0 / 30), sliding = still;
  const int feet[] = {sk.find("LeftFoot"), sk.find("RightFoot")};
  ASSERT_GE(feet[0], 0);
  for (int f = 0; f < 30; ++f)
    for (int j = 0; j < sk.num_joints(); ++j) {
      still.translation(f, j) = sliding.translation(f, j) = sk.offset(j);
      if (j == 0) {
        still.translation(f, j).y = sliding.translation(f, j).y = 0;
        sliding.translation(f, j).x = f / 30.0 / u;  // 1 m/s
      }
    }
  // Stand the body so its lowest foot joint is at 2 cm.
  const auto lowest = [&](const Clip& c) {
    auto p = fk_positions(sk, c, 0);
    double y = 1e9;
    for (const int j : feet) y = std::min(y, p[j].y);
    for (int j = 0; j < sk.num_joints(); ++j)
      if (sk.parent(j) == feet[0] || sk.parent(j) == feet[1]) y = std::min(y, p[j].y);
    return y;
  };
  const double lift = 0.02 / u - lowest(still);
  for (Clip* c : {&still, &sliding})
    for (int f = 0; f < 30; ++f) c->translation(f, 0).y += lift;
  std::vector<Clip> a{still}, b{sliding};
  EXPECT_EQ(foot_skating_ratio(sk, a).ratio, 0.0);
  EXPECT_GT(foot_skating_ratio(sk, b).ratio, 0.45);  // both feet, or the toes, on the floor and sliding
}

// The LAFAN1 targets on unseen Bandai clips: the database's in-betweening beats interpolation's
// L2P at 30 and 45 frames (issue 29), on the same windows, and every figure is finite.
TEST(Evaluation, BandaiInbetweeningBeatsInterpolationOnHeldOutClips) {
  const Split* s = bandai_split();
  if (!s) GTEST_SKIP() << "shared data absent";
  auto r = evaluate_inbetweening(s->db, s->held_out);
  ASSERT_TRUE(r.ok()) << r.error().to_string();
  const auto get = [&](const std::string& m, int gap) {
    for (const auto& x : *r)
      if (x.method == m && x.gap == gap) return x;
    ADD_FAILURE() << m << " " << gap;
    return InbetweenScore{};
  };
  for (const int gap : {5, 15, 30, 45}) {
    const auto z = get("zero-velocity", gap), i = get("interpolation", gap), g = get("graph", gap), m = get("matching", gap);
    std::printf("gap %2d (%d windows): L2P zero-v %.3f interp %.3f graph %.3f matching %.3f; L2Q %.3f %.3f %.3f %.3f; NPSS %.4f %.4f %.4f %.4f\n", gap,
                g.windows, z.l2p, i.l2p, g.l2p, m.l2p, z.l2q, i.l2q, g.l2q, m.l2q, z.npss, i.npss, g.npss, m.npss);
    EXPECT_GT(g.windows, 20);
    for (const auto& x : {z, i, g, m}) EXPECT_TRUE(std::isfinite(x.l2p) && std::isfinite(x.l2q) && std::isfinite(x.npss));
    if (gap >= 30) {
      EXPECT_LT(g.l2p, i.l2p) << gap;
      EXPECT_LT(m.l2p, i.l2p) << gap;
    }
    EXPECT_LT(i.l2p, z.l2p) << "interpolation beats holding the pose (as in LAFAN1's table)";
  }
}

// A held-out clip the database holds is refused by the command; the whole report comes out.
TEST(Evaluation, BandaiReportHasEverySection) {
  const Split* s = bandai_split();
  if (!s) GTEST_SKIP() << "shared data absent";
  EvalOptions o;
  o.walks = 2;
  o.inbetween.gaps = {15};
  auto r = evaluate(s->db, s->held_out, o);
  ASSERT_TRUE(r.ok()) << r.error().to_string();
  EXPECT_EQ(r->inbetween.size(), 4u);
  EXPECT_EQ(r->skating.size(), 4u);
  EXPECT_EQ(r->response.size(), 4u);
  ASSERT_EQ(r->joins.size(), 3u);
  for (const auto& j : r->joins) EXPECT_LE(j.max, 1.0) << j.mode;
  for (const auto& x : r->response) EXPECT_GT(x.requests, 0);
  const std::string text = eval_to_text(*r);
  EXPECT_NE(text.find("L2P"), std::string::npos);
  EXPECT_TRUE(eval_to_json(*r).contains("foot_skating"));
}
