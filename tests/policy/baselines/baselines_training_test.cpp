// Every baseline overfits a tiny set through the shared training loop: its main loss falls well
// below where it started. Slow under the sanitizers, so labelled slow.
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "tests/policy/baselines/baselines_fixture.h"

namespace skytopia::policy::baselines {
namespace {

using testing::expect_overfits;
using testing::mean_term;
using testing::trained;

TEST(Bc, ATinyOverfitRunDrivesItsLossDown) {
  expect_overfits("bc", "act", 0.6);
  EXPECT_EQ(read_meta(trained("bc", 200) + "/checkpoint.pt").config.method, "bc");
}

TEST(Act, ATinyOverfitRunDrivesItsLossDown) {
  expect_overfits("act", "act", 0.7);
  std::ifstream log(trained("act", 200) + "/loss.csv");
  std::string header;
  std::getline(log, header);
  EXPECT_EQ(header, "kind,step,lr,loss,act,kl,grad_norm,seconds");
}

TEST(Nomad, ATinyOverfitRunDrivesItsLossDown) {
  expect_overfits("nomad", "diffusion", 0.7);
  EXPECT_GT(mean_term(trained("nomad", 200) + "/loss.csv", "distance", 0, 10), 0.0);
}

TEST(Vint, ATinyOverfitRunDrivesItsLossDown) { expect_overfits("vint", "waypoints", 0.6); }

TEST(Nwm, ATinyOverfitRunDrivesItsLossesDown) {
  expect_overfits("nwm", "recon", 0.7);
  expect_overfits("nwm", "predict", 0.7);
}

TEST(Navmorph, ATinyOverfitRunDrivesItsLossDown) { expect_overfits("navmorph", "waypoints", 0.6); }

}  // namespace
}  // namespace skytopia::policy::baselines
