// The speed adjustment's shared state: the γ̈_d profile in closed form against a numerical
// integration, and the merge rule's independence of the order in which requests arrive.

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "vehicle/core/pace_profile.hpp"
#include "vehicle/core/shared_pace.hpp"

namespace fleet::vehicle {
namespace {

PaceRequest Request(std::uint16_t origin, std::uint32_t epoch, double t0, double accel = -0.2, double ramp = 1.0,
                    double hold = 2.0) {
  return PaceRequest{origin, epoch, PaceProfile{t0, accel, ramp, hold}};
}

TEST(PaceProfileTest, ClosedFormsMatchAnIntegrationOfGammaDDot) {
  for (const PaceProfile p : {PaceProfile{1.0, 0.25, 1.5, 2.0}, PaceProfile{0.0, -0.3, 2.0, 0.0},
                              PaceProfile{3.0, 0.1, 0.0, 4.0}}) {
    // Integrate γ̈_d twice with a fine step (independent of the closed forms).
    const double dt = 1e-4;
    double gamma_dot = 1.0, offset = 0.0;
    for (double t = -1.0; t < p.End() + 2.0; t += dt) {
      EXPECT_NEAR(p.GammaDotD(t), gamma_dot, 1e-3) << "t = " << t;
      EXPECT_NEAR(p.Offset(t), offset, 1e-3) << "t = " << t;
      const double a = p.GammaDDotD(t + 0.5 * dt);
      offset += (gamma_dot - 1.0) * dt + 0.5 * a * dt * dt;
      gamma_dot += a * dt;
    }
    EXPECT_NEAR(gamma_dot, 1.0, 1e-3);  // back to the planned pace
    EXPECT_NEAR(p.Offset(p.End() + 5.0), p.TotalShift(), 1e-12);
  }
}

TEST(PaceProfileTest, HoldsAtTheRampsEndValue) {
  const PaceProfile p{2.0, -0.2, 1.0, 3.0};
  EXPECT_DOUBLE_EQ(p.GammaDotD(1.9), 1.0);
  EXPECT_NEAR(p.GammaDotD(4.0), 0.8, 1e-12);
  EXPECT_DOUBLE_EQ(p.GammaDDotD(2.5), -0.2);
  EXPECT_DOUBLE_EQ(p.GammaDDotD(4.0), 0.0);
  EXPECT_DOUBLE_EQ(p.GammaDDotD(6.5), 0.2);
  EXPECT_DOUBLE_EQ(p.GammaDotD(7.0), 1.0);
  EXPECT_NEAR(p.TotalShift(), -0.2 * 1.0 * 4.0, 1e-12);
}

TEST(SharedPaceTest, EveryArrivalOrderSettlesOnTheSameRequest) {
  std::vector<PaceRequest> requests = {Request(3, 1, 5.0), Request(1, 1, 5.5, 0.2), Request(2, 4, 5.0),
                                       Request(4, 1, 6.0)};
  std::vector<int> order = {0, 1, 2, 3};
  do {
    SharedPace pace;
    for (int i : order) pace.Offer(requests[static_cast<std::size_t>(i)], 5.0);
    EXPECT_EQ(pace.held().origin, 2) << "earliest t0, then the smaller origin";
    EXPECT_EQ(pace.held().epoch, 4u);
  } while (std::next_permutation(order.begin(), order.end()));
}

TEST(SharedPaceTest, EndedNonFiniteAndEmptyRequestsAreIgnored) {
  SharedPace pace;
  EXPECT_FALSE(pace.Offer(PaceRequest{}, 0.0));
  EXPECT_FALSE(pace.Offer(Request(1, 1, 0.0), 100.0)) << "relayed after its end";
  PaceRequest nan = Request(1, 1, 0.0);
  nan.profile.accel = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(pace.Offer(nan, 0.0));
  PaceRequest negative = Request(1, 1, 0.0);
  negative.profile.hold = -1.0;
  EXPECT_FALSE(pace.Offer(negative, 0.0));
  EXPECT_FALSE(pace.held().valid());
  EXPECT_DOUBLE_EQ(pace.GammaDotD(1.0), 1.0);
  EXPECT_DOUBLE_EQ(pace.GammaDDotD(1.0), 0.0);
}

TEST(SharedPaceTest, ExpiresAndKeepsTheShiftInGammaD) {
  SharedPace pace;
  const PaceRequest r = Request(2, 1, 1.0, -0.2, 1.0, 2.0);
  ASSERT_TRUE(pace.Offer(r, 1.0));
  EXPECT_FALSE(pace.Offer(r, 1.1)) << "the same request again changes nothing";
  EXPECT_TRUE(pace.Holds(2.0));
  EXPECT_NEAR(pace.GammaDotD(2.0), 0.8, 1e-12);
  pace.Expire(10.0);
  EXPECT_FALSE(pace.held().valid());
  EXPECT_NEAR(pace.GammaD(10.0, 0.0), 10.0 + r.profile.TotalShift(), 1e-12);
  EXPECT_TRUE(pace.Offer(Request(3, 1, 10.0), 10.0)) << "a new request once the old one ended";
}

TEST(SharedPaceTest, AReleaseOfAHoldWinsInEveryOrder) {
  // The same t0 and origin, a newer epoch, the hold cut short: the release wins and the hold
  // does not come back, whichever arrives first.
  const PaceRequest hold = Request(2, 1, 1.0, -0.25, 4.0, 3600.0);
  PaceRequest release = hold;
  release.epoch = 2;
  release.profile.hold = 5.0;
  SharedPace a, b;
  ASSERT_TRUE(a.Offer(hold, 2.0));
  EXPECT_TRUE(a.Offer(release, 10.0));
  ASSERT_TRUE(b.Offer(release, 10.0));
  EXPECT_FALSE(b.Offer(hold, 10.1));
  for (SharedPace* pace : {&a, &b}) {
    EXPECT_EQ(pace->held().epoch, 2u);
    pace->Expire(20.0);
    EXPECT_FALSE(pace->Offer(hold, 20.0)) << "the released hold is not taken up again";
  }
}

TEST(SharedPaceTest, ARequestThatLostDoesNotComeBackWhenTheWinnerEnds) {
  // Y (t0 = 2) is held, then X (t0 = 1) wins; X ends at 1 + 2 + 1 = 4 while Y would run to 6. A
  // relayed copy of Y after that must be refused here as on a vehicle that got X first.
  const PaceRequest x = Request(1, 1, 1.0, -0.2, 1.0, 1.0);
  const PaceRequest y = Request(3, 1, 2.0, 0.2, 1.0, 2.0);
  SharedPace replaced, direct;
  ASSERT_TRUE(replaced.Offer(y, 2.0));
  ASSERT_TRUE(replaced.Offer(x, 2.1));
  ASSERT_TRUE(direct.Offer(x, 2.1));
  EXPECT_FALSE(direct.Offer(y, 2.2));
  for (SharedPace* pace : {&replaced, &direct}) {
    pace->Expire(4.5);
    EXPECT_FALSE(pace->held().valid());
    EXPECT_FALSE(pace->Offer(y, 4.5)) << "Y lost to X while both were in force";
    EXPECT_FALSE(pace->Offer(x, 3.9)) << "X has ended here";
    EXPECT_TRUE(pace->Offer(Request(2, 1, 5.0), 5.0)) << "a request after X's end is a new one";
  }
}

}  // namespace
}  // namespace fleet::vehicle
