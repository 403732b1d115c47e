// Transitions at contact changes (TransitionFrames::ContactChanges, graph/transitions.h): which
// frames a transition may use, that every stored transition uses only those, and that the
// options name the mode and refuse what it cannot do.
#include <set>

#include "segue/clip/edit.h"
#include "segue/database/database.h"
#include "segue/io/bvh.h"
#include "segue/io/motion.h"
#include "segue/database/options.h"
#include "segue/graph/features.h"
#include "segue/graph/transitions.h"
#include "segue/sample/locomotion.h"
#include "test_util.h"

using namespace segue;
namespace fs = std::filesystem;

namespace {
FrameFeatures two_clips(int frames_a, int frames_b, double frame_time) {
  const Skeleton s = sample_humanoid();
  const Clip src = generate_locomotion(s, builtin_sample_specs()[0], 30);
  Clip a = clip_slice(src, 0, frames_a), b = clip_slice(src, 7, 7 + frames_b);
  a.set_frame_time(frame_time);
  b.set_frame_time(frame_time);
  return compute_features(s, {&a, &b});
}
}  // namespace

// Frames where the contacts change and one every contact_gap seconds where none does, never a
// clip's first; the compact features are the input's rows, and a clip may keep none.
TEST(ContactChanges, TheFramesAreContactChangesAndGapFrames) {
  const FrameFeatures f = two_clips(40, 30, 0.1);  // 10 fps: a gap of 0.5 s is 5 frames
  ASSERT_EQ(f.num_frames, 70);
  std::vector<std::uint8_t> contacts(70, 1);
  // Clip 0 (rows 0..39): changes at 3 and 4; 4 -> 20 has none for 16 frames; a change at 20.
  contacts.at(3) = 3;
  for (int r = 4; r < 20; ++r) contacts[r] = 2;
  for (int r = 20; r < 40; ++r) contacts[r] = 0;
  // Clip 1 (rows 40..69): no change at all; a change at its first frame (row 40 against row 39,
  // the other clip's last) is none.
  const TransitionFrameSet s = contact_change_frames(f, contacts, 0.5);
  // Each clip's first two frames and its last count too (issue 29: the frames before a clip's
  // first change and after its last fell out of the largest component); the first is landed on only.
  const std::vector<int> want = {0,  1,  3,  4,  9,  14, 19, 20, 25, 30, 35, 39,  // clip 0: ends, changes and gap frames
                                 40, 41, 46, 51, 56, 61, 66, 69};                 // clip 1: ends and gap frames
  EXPECT_EQ(s.row, want);
  ASSERT_EQ(s.features.clip_start, (std::vector<int>{0, 12, 20}));
  ASSERT_EQ(s.features.num_frames, 20);
  for (std::size_t q = 0; q < s.row.size(); ++q) EXPECT_EQ(s.landing_only[q], s.row[q] == 0 || s.row[q] == 40 ? 1 : 0) << q;
  const auto J = static_cast<std::size_t>(f.num_joints);
  for (std::size_t q = 0; q < s.row.size(); ++q) {
    const auto r = static_cast<std::size_t>(s.row[q]);
    EXPECT_EQ(s.compact[r], static_cast<int>(q));
    EXPECT_EQ(s.features.height[q], f.height[r]);
    EXPECT_EQ(s.contacts[q], contacts[r]);
    for (std::size_t k = 0; k < J; ++k) {
      const Quat a = s.features.rotation[q * J + k], b = f.rotation[r * J + k];
      EXPECT_TRUE(a.w == b.w && a.x == b.x && a.y == b.y && a.z == b.z) << q << " joint " << k;
      EXPECT_EQ(length_sq(s.features.angular_velocity[q * J + k] - f.angular_velocity[r * J + k]), 0.0) << q << " joint " << k;
    }
  }
  EXPECT_EQ(s.compact[0], 0);
  EXPECT_EQ(s.compact[40], 12);
  EXPECT_EQ(s.compact[2], -1);
  EXPECT_EQ(s.features.variation, f.variation);
  // A gap in seconds: at 20 fps the same 0.5 s is 10 frames (counted from the second frame). A
  // clip shorter than the gap keeps its ends only.
  const FrameFeatures g = two_clips(40, 6, 0.05);
  const TransitionFrameSet t = contact_change_frames(g, std::vector<std::uint8_t>(static_cast<std::size_t>(g.num_frames), 1), 0.5);
  EXPECT_EQ(t.row, (std::vector<int>{0, 1, 11, 21, 31, 39, 40, 41, 45}));
  EXPECT_EQ(t.features.clip_start, (std::vector<int>{0, 6, 9}));
  EXPECT_EQ(t.features.clip_of(5), 0);
}

// Every transition of a database built so leaves from a frame whose next frame is a transition
// frame and lands on one, with the feet agreeing; and it is much sparser than every frame's.
TEST(ContactChanges, EveryTransitionLeavesAndLandsAtAContactChangeOrGapFrame) {
  const std::string dir = test::write_sample_clips("segue_contact_changes_samples");
  {
    // A clip too short to hold a transition frame: its features are empty in the scan.
    const Skeleton skel = sample_humanoid();
    const Clip shortest = clip_slice(generate_locomotion(skel, builtin_sample_specs()[0], 30), 0, 3);
    ASSERT_TRUE(save_bvh(bvh_from_motion(skel, shortest), dir + "/zz_three_frames.bvh").ok());
  }
  const std::string every = test::temp_path("segue_cc_every.db"), sparse = test::temp_path("segue_cc_sparse.db");
  for (const auto& p : {every, sparse})
    for (const char* ext : {"", "-wal", "-shm"}) fs::remove(p + ext);
  DatabaseOptions o;
  auto e = build_database(every, {dir}, o);
  ASSERT_TRUE(e.ok()) << e.error().to_string();
  o.transitions.frames = TransitionFrames::ContactChanges;
  auto b = build_database(sparse, {dir}, o);
  ASSERT_TRUE(b.ok()) << b.error().to_string();
  EXPECT_EQ(b->transition_frames, TransitionFrames::ContactChanges);
  auto db = load_database(sparse);
  ASSERT_TRUE(db.ok()) << db.error().to_string();
  EXPECT_EQ(db->info.transition_frames, TransitionFrames::ContactChanges);
  // The frame set again, from what the file stores.
  FrameFeatures layout;
  for (const Clip& c : db->clips) {
    layout.clip_start.push_back(layout.num_frames);
    layout.num_frames += c.num_frames();
    layout.frame_time.push_back(c.frame_time());
  }
  layout.clip_start.push_back(layout.num_frames);
  std::set<int> frames;
  {
    // contact_change_frames copies features: give it empty ones of the right size.
    layout.num_joints = 0;
    layout.height.assign(layout.num_frames, 0.0);
    layout.root_velocity.assign(layout.num_frames, Vec3{});
    const TransitionFrameSet s = contact_change_frames(layout, db->contacts, o.transitions.contact_gap);
    frames.insert(s.row.begin(), s.row.end());
  }
  ASSERT_FALSE(db->transitions.empty());
  int changes = 0;
  for (const Transition& t : db->transitions) {
    EXPECT_TRUE(frames.count(t.from + 1)) << "transition " << t.from << " -> " << t.to << " does not leave before a transition frame";
    EXPECT_TRUE(frames.count(t.to)) << "transition " << t.from << " -> " << t.to << " does not land on a transition frame";
    EXPECT_EQ(db->contacts[static_cast<std::size_t>(t.from) + 1], db->contacts[t.to]);
    if (db->contacts[t.to] != db->contacts[static_cast<std::size_t>(t.to) - 1]) ++changes;
  }
  EXPECT_GT(changes, static_cast<int>(db->transitions.size()) / 2) << "most transitions should land where a foot plants or lifts";
  EXPECT_LT(b->counts.pairs * 10, e->counts.pairs) << "the scan should compare a small share of the pairs";
  // Frames before a clip's first landing frame and after its last leaving one are never reached:
  // on these short clips a quarter (Bandai's: 9%).
  EXPECT_GT(b->frames_in_largest, b->frames * 2 / 3);
  std::printf(
      "samples: every frame %lld transitions from %lld pairs; contact changes %lld transitions from %lld pairs (%.1f%%), %d of them landing on a change\n",
      e->transitions, e->counts.pairs, b->transitions, b->counts.pairs, 100.0 * static_cast<double>(b->counts.pairs) / static_cast<double>(e->counts.pairs),
      changes);
}

TEST(ContactChanges, OptionsNameTheModeAndRefuseAWindow) {
  DatabaseOptions o;
  ASSERT_TRUE(options_from_text(R"({"transitions_at": "contact_changes", "contact_gap": 0.25})", o, "c.json").ok());
  EXPECT_EQ(o.transitions.frames, TransitionFrames::ContactChanges);
  EXPECT_EQ(o.transitions.contact_gap, 0.25);
  EXPECT_TRUE(o.validate().ok());
  const auto j = options_to_json(o);
  EXPECT_EQ(j.at("transitions_at"), "contact_changes");
  DatabaseOptions back;
  ASSERT_TRUE(options_from_json(j, back, "stored parameters").ok());
  EXPECT_EQ(back.transitions.frames, TransitionFrames::ContactChanges);
  EXPECT_EQ(options_to_json(DatabaseOptions{}).at("transitions_at"), "every_frame");
  o.transitions.window = 3;
  const Status w = o.validate();
  ASSERT_FALSE(w.ok());
  EXPECT_NE(w.error().message.find("window"), std::string::npos) << w.error().message;
  DatabaseOptions bad;
  const Status n = options_from_text(R"({"transitions_at": "footsteps"})", bad, "c.json");
  ASSERT_FALSE(n.ok());
  EXPECT_NE(n.error().message.find("every_frame or contact_changes, found 'footsteps'"), std::string::npos) << n.error().message;
  o.transitions.window = 1;
  o.transitions.contact_gap = 0;
  EXPECT_FALSE(o.validate().ok());
}
