// clip/contacts.h: foot contacts against the sample generator's own planted phases, and the
// thresholds' independence from units.
#include <gtest/gtest.h>

#include "segue/clip/contacts.h"
#include "segue/clip/edit.h"
#include "segue/sample/locomotion.h"

using namespace segue;

TEST(Contacts, MissingFeetGiveNoContacts) {
  const Skeleton s = sample_humanoid();
  const Clip c = generate_locomotion(s, builtin_sample_specs().front(), 30);
  const auto none = foot_contacts(s, c, -1, s.find("RightAnkle"));
  ASSERT_EQ(none.size(), static_cast<std::size_t>(c.num_frames()));
  for (const auto b : none) EXPECT_EQ(b, 0);
  EXPECT_EQ(leg_length(s, -1), 0.0);
  EXPECT_EQ(leg_length(s, 0), 0.0);  // the root has no thigh
}

TEST(Contacts, LegLengthIsThighPlusShin) {
  const Skeleton s = sample_humanoid();
  const int foot = s.find("LeftAnkle"), shin = s.parent(foot);
  EXPECT_DOUBLE_EQ(leg_length(s, foot), length(s.offset(foot)) + length(s.offset(shin)));
  const ContactThresholds t = contact_thresholds(100);
  EXPECT_DOUBLE_EQ(t.height, 5);
  EXPECT_DOUBLE_EQ(t.speed, 50);
}

TEST(Contacts, AgreeWithTheGeneratorsPlantedFeet) {
  const Skeleton s = sample_humanoid();
  const int lf = s.find("LeftAnkle"), rf = s.find("RightAnkle");
  for (const auto& spec : builtin_sample_specs()) {
    const Clip c = generate_locomotion(s, spec, 30);
    const auto found = foot_contacts(s, c, lf, rf);
    const auto truth = locomotion_contacts(spec, 30, c.num_frames());
    int agree = 0, total = 0;
    for (int f = 0; f < c.num_frames(); ++f)
      for (int k = 0; k < 2; ++k) {
        agree += ((found[f] >> k) & 1) == (truth[f][k] ? 1 : 0);
        ++total;
      }
    EXPECT_GT(agree, total * 85 / 100) << spec.name << ": " << agree << " of " << total;
  }
}

TEST(Contacts, TheSameInAnyUnit) {
  const Skeleton s = sample_humanoid();
  const Clip c = generate_locomotion(s, builtin_sample_specs().front(), 30);
  const int lf = s.find("LeftAnkle"), rf = s.find("RightAnkle");
  const Skeleton m = skeleton_scaled(s, 0.01);
  Clip cm = c;
  clip_scale(cm, 0.01);
  EXPECT_EQ(foot_contacts(s, c, lf, rf), foot_contacts(m, cm, lf, rf));
}
