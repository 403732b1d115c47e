// Spline paths (synth/spline.h) and their path files, and following them on the Bandai walks.
#include "segue/synth/spline.h"

#include <cmath>

#include "segue/synth/inputs.h"
#include "segue/synth/synthesizer.h"
#include "test_util.h"

using namespace segue;

namespace {
double gap(const GroundPoint& a, const GroundPoint& b) { return std::hypot(a[0] - b[0], a[1] - b[1]); }
double nearest(const std::vector<GroundPoint>& curve, const GroundPoint& p) {
  double best = 1e300;
  for (const auto& q : curve) best = std::min(best, gap(q, p));
  return best;
}
}  // namespace

TEST(Spline, CatmullRomPassesThroughItsPointsAtEvenSpacing) {
  const std::vector<GroundPoint> c = {{0, 0}, {1, 4}, {-1, 8}, {0, 12}};
  auto s = sample_spline(SplineKind::CatmullRom, c, 0.1);
  ASSERT_TRUE(s.ok());
  for (const auto& p : c) EXPECT_LT(nearest(*s, p), 0.06);
  EXPECT_LT(gap(s->front(), c.front()), 1e-12);
  EXPECT_LT(gap(s->back(), c.back()), 1e-12);
  for (std::size_t k = 1; k + 1 < s->size(); ++k) EXPECT_NEAR(gap((*s)[k - 1], (*s)[k]), 0.1, 2e-3);
  // Unevenly spaced points: centripetal parameterization keeps the curve near the chords (no loops).
  const std::vector<GroundPoint> uneven = {{0, 0}, {0.1, 5}, {0.2, 5.1}, {5, 5.2}};
  auto u = sample_spline(SplineKind::CatmullRom, uneven, 0.05);
  ASSERT_TRUE(u.ok());
  for (const auto& p : *u) EXPECT_GT(p[1], -0.3);
}

TEST(Spline, BezierEndsAtItsPointsAndBadInputIsRefused) {
  const std::vector<GroundPoint> c = {{0, 0}, {0, 4}, {4, 8}, {8, 8}};
  auto s = sample_spline(SplineKind::Bezier, c, 0.1);
  ASSERT_TRUE(s.ok());
  EXPECT_LT(gap(s->back(), c.back()), 1e-12);
  EXPECT_LT(nearest(*s, {2.5, 5.5}), 0.06);  // B(1/2) = (P0 + 3 P1 + 3 P2 + P3) / 8
  EXPECT_FALSE(sample_spline(SplineKind::Bezier, {{0, 0}, {1, 1}, {2, 2}}, 0.1).ok());
  EXPECT_FALSE(sample_spline(SplineKind::CatmullRom, {{1, 1}, {1, 1}}, 0.1).ok());
  EXPECT_FALSE(sample_spline(SplineKind::CatmullRom, {{0, 0}, {1, 1}}, 0).ok());
  auto f = parse_path(R"({"catmull_rom": [[0, 0], [1, 5], [0, 10]]})", "p.json");
  ASSERT_TRUE(f.ok()) << f.error().to_string();
  EXPECT_GT(f->size(), 90u);
  auto b = parse_path(R"({"bezier": [[0, 0], [0, 1], [1, 2]]})", "p.json");
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.error().message.find("3n + 1"), std::string::npos);
  EXPECT_EQ(b.error().file, "p.json");
}

// The issue's paths, followed from a walk on the Bandai set within 0.15 m RMS.
TEST(Spline, BandaiWalksFollowSplineAndShapePathsClosely) {
  const std::vector<std::string> files = test::bandai_dataset2();
  if (files.empty()) GTEST_SKIP() << "shared data absent";
  const std::string path = test::temp_path("spline_bandai.sqlite");
  ASSERT_TRUE(build_database(path, files).ok());
  auto db = load_database(path);
  ASSERT_TRUE(db.ok());
  struct Case {
    const char* name;
    std::vector<GroundPoint> points;
  };
  std::vector<Case> cases;
  for (const char* shape : {"s:20", "circle:3", "eight:3"}) cases.push_back({shape, std::move(path_shape(shape)).value()});
  cases.push_back({"catmull-rom S", std::move(sample_spline(SplineKind::CatmullRom, {{0, 0}, {1.5, 5}, {-1.5, 10}, {1.5, 15}, {0, 20}})).value()});
  cases.push_back({"bezier bend", std::move(sample_spline(SplineKind::Bezier, {{0, 0}, {0, 4}, {2, 8}, {6, 8}, {10, 8}, {12, 4}, {12, 0}})).value()});
  for (const Case& c : cases) {
    SynthOptions o;
    o.mode = SynthMode::Path;
    o.seconds = 0;
    o.clip = "dataset-2_walk_normal_001";
    o.path = c.points;
    auto r = synthesize(*db, o);
    ASSERT_TRUE(r.ok()) << r.error().to_string();
    std::printf("%-14s %5.1f m: %.3f m RMS (max %.2f), planning %.0f ms\n", c.name, r->report.path_length_m, r->report.path_rms_m, r->report.path_max_m,
                r->report.planning_seconds * 1e3);
    EXPECT_TRUE(r->report.path_completed) << c.name;
    EXPECT_LT(r->report.path_rms_m, 0.15) << c.name;
  }
}
