// synth/stream.h: playing on reproduces the clip; a jump is joined without a pop; locked feet stay.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "segue/clip/fk.h"
#include "segue/database/database.h"
#include "segue/synth/stream.h"
#include "test_util.h"

using namespace segue;

namespace {
const MotionDatabase& sample_db() {
  static const MotionDatabase db = [] {
    const std::string dir = test::write_sample_clips("stream");
    if (!build_database(dir + "/db.sqlite", {dir}).ok()) std::abort();
    auto d = load_database(dir + "/db.sqlite");
    if (!d) std::abort();
    return std::move(d).value();
  }();
  return db;
}
}  // namespace

TEST(Stream, PlayingOnReproducesTheClip) {
  const MotionDatabase& db = sample_db();
  StreamOptions free_feet;
  free_feet.lock_feet = false;  // the clip exactly: no IK on it
  MotionStream s(db, free_feet);
  const int first = db.info.clip_first_row[0];
  s.start(first, Ground{});
  const Clip& src = db.clips[0];
  for (int f = 1; f < src.num_frames(); ++f) {
    s.push(first + f);
    for (int j = 0; j < src.num_joints(); ++j) ASSERT_LT(test::rot_diff(s.rotations()[j], src.rotation(f, j)), 1e-9) << f << " " << j;
    ASSERT_LT(length(s.translations()[0] - src.translation(f, 0)), 1e-9) << f;
  }
}

TEST(Stream, AJumpIsJoinedWithoutAPop) {
  const MotionDatabase& db = sample_db();
  ASSERT_FALSE(db.transitions.empty());
  // A transition between two different clips, with 5 frames before it and 10 after it in their clips.
  const DatabaseRows rows(db);
  const auto it = std::find_if(db.transitions.begin(), db.transitions.end(), [&](const Transition& x) {
    return db.clip_of(x.from) != db.clip_of(x.to) && rows.frame(x.from) >= 5 && rows.frame(x.to) + 10 < rows.frames(db.clip_of(x.to));
  });
  ASSERT_NE(it, db.transitions.end());
  const Transition t = *it;
  // The largest change of any joint's local rotation from one frame to the next.
  const int J = db.skeleton.num_joints();
  const auto change = [J](std::span<const Quat> a, std::span<const Quat> b) {
    double m = 0;
    for (int k = 1; k < J; ++k) m = std::max(m, test::rot_diff(a[k], b[k]));
    return m;
  };
  const auto src = [&](int row) { return db.clips[db.clip_of(row)].rotations(rows.frame(row)); };
  double natural = 0;  // per-frame change of the source motion around the jump
  for (int r = t.from - 5; r < t.from; ++r) natural = std::max(natural, change(src(r), src(r + 1)));
  for (int r = t.to; r < t.to + 9; ++r) natural = std::max(natural, change(src(r), src(r + 1)));
  const double cut = change(src(t.from), src(t.to));  // what playing `to` right after `from` would show
  StreamOptions o;
  if (std::getenv("SEGUE_TEST_CUT")) o.half_life = 1e-6;  // (to see this test fail: a join that is a cut)
  MotionStream s(db, o);
  s.start(t.from - 5, Ground{});
  for (int k = 1; k <= 5; ++k) s.push(t.from - 5 + k);
  std::vector<Quat> prev(s.rotations().begin(), s.rotations().end());
  double at_jump = 0;
  for (int k = 0; k < 10; ++k) {
    s.push(t.to + k);
    at_jump = std::max(at_jump, change(prev, s.rotations()));
    prev.assign(s.rotations().begin(), s.rotations().end());
  }
  // Inertialization spreads the difference between the clips over the following frames: no frame
  // changes much more than the motion itself does, however large the cut.
  EXPECT_LT(at_jump, 1.5 * natural + 1e-3) << "natural " << natural << " rad/frame, cut " << cut << ", joined " << at_jump;
  std::printf("jump: natural %.4f rad/frame, cut %.4f, joined %.4f\n", natural, cut, at_jump);
  if (cut > 2 * natural) {
    EXPECT_LT(at_jump, cut);
  }
}

TEST(Stream, LockedFeetDoNotSlideWhilePlanted) {
  const MotionDatabase& db = sample_db();
  StreamOptions o;
  o.lock_feet = true;
  MotionStream s(db, o);
  const int first = db.info.clip_first_row[0];
  s.start(first, Ground{});
  const int lf = db.skeleton.find("LeftFoot");
  ASSERT_GE(lf, 0);
  std::vector<Quat> wr(static_cast<std::size_t>(db.skeleton.num_joints()));
  std::vector<Vec3> wp(wr.size());
  Vec3 prev{};
  bool was = false;
  double slide = 0;
  for (int f = 1; f < db.clips[0].num_frames(); ++f) {
    s.push(first + f);
    fk_frame(db.skeleton, s.rotations(), s.translations(), wr, wp);
    const bool planted = db.contacts[first + f] & 1;
    const Vec3 p = wp[lf];
    if (planted && was) slide = std::max(slide, std::hypot(p.x - prev.x, p.z - prev.z));
    prev = p;
    was = planted;
  }
  EXPECT_LT(slide, 1e-6);
}
