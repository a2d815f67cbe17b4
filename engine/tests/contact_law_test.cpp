#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "dst/engine/contact_law.hpp"

namespace dst::contact {
namespace {

TEST(TangentialSpring, ElasticBelowCoulombLimit) {
  double hx = 0, hy = 0;
  // normal along +y, relative tangential velocity +x
  const auto r = TangentialSpring(hx, hy, 0.0, 1.0, 1e-3, 0.0, 1.0, 100.0, 1.0, 10.0);
  EXPECT_FALSE(r.sliding);
  EXPECT_DOUBLE_EQ(hx, 1e-3);
  EXPECT_DOUBLE_EQ(r.ftx, -100.0 * 1e-3);
  EXPECT_DOUBLE_EQ(r.fty, 0.0);
}

TEST(TangentialSpring, SlidesExactlyAtCoulombLimit) {
  double hx = 0, hy = 0;
  const double kt = 100.0, mu = 0.7, fn = 2.0;
  TangentialResult r{};
  for (int k = 0; k < 100; ++k) r = TangentialSpring(hx, hy, 0.0, 1.0, 0.01, 0.0, 1.0, kt, mu, fn);
  EXPECT_TRUE(r.sliding);
  EXPECT_NEAR(std::hypot(r.ftx, r.fty), mu * fn, 1e-14);
  EXPECT_LT(r.ftx, 0.0);  // opposes the relative motion
  // the spring is rescaled on slip so that k_t |xi| = mu f_n
  EXPECT_NEAR(kt * std::hypot(hx, hy), mu * fn, 1e-14);
}

TEST(TangentialSpring, HistoryRotatesIntoNewTangentKeepingLength) {
  double hx = 0.01, hy = 0.0;  // tangent of normal (0, 1)
  const double a = 0.3;        // the normal turns by a
  const double nx = -std::sin(a), ny = std::cos(a);
  TangentialSpring(hx, hy, nx, ny, 0.0, 0.0, 1.0, 100.0, 1.0, 100.0);
  EXPECT_NEAR(hx * nx + hy * ny, 0.0, 1e-15);
  EXPECT_NEAR(std::hypot(hx, hy), 0.01, 1e-15);
}

TEST(TangentialSpring, FrictionlessContactResetsSpring) {
  double hx = 0.02, hy = -0.01;
  const auto r = TangentialSpring(hx, hy, 0.0, 1.0, 1.0, 0.0, 1.0, 100.0, 0.0, 5.0);
  EXPECT_EQ(hx, 0.0);
  EXPECT_EQ(hy, 0.0);
  EXPECT_EQ(r.ftx, 0.0);
  EXPECT_EQ(r.fty, 0.0);
}

TEST(FrictionRules, CriticalLoadSwitchesAtFcl) {
  const CriticalLoadRule clm{1.0, 0.5};
  EXPECT_EQ(clm(0.49, 0, 0), 0.0);
  EXPECT_EQ(clm(0.5, 0, 0), 0.0);  // strictly above f_cl (paper Eq. 1)
  EXPECT_EQ(clm(0.51, 0, 0), 1.0);
}

TEST(FrictionRules, ShiftedCriticalLoadCapsAtMuTimesTheLoadAboveFcl) {
  // LF_DEM's cap |f_t| <= mu (f_n - f_cl): mu_ij f_n must equal mu (f_n - f_cl).
  const CriticalLoadShiftedRule shifted{0.8, 0.5};
  EXPECT_EQ(shifted(0.5, 0, 0), 0.0);  // no friction at or below the switch
  EXPECT_EQ(shifted(0.3, 0, 0), 0.0);
  for (double fn : {0.51, 0.75, 2.0, 50.0}) {
    EXPECT_NEAR(shifted(fn, 0, 0) * fn, 0.8 * (fn - 0.5), 1e-14) << fn;
  }
  EXPECT_NEAR(shifted(1e9, 0, 0), 0.8, 1e-9);  // the paper's CLM far above f_cl
}

TEST(FrictionRules, BinaryNeedsTwoFrictionalDisks) {
  const BinaryRule b;
  EXPECT_EQ(b(1.0, 1.0, 1.0), 1.0);
  EXPECT_EQ(b(1.0, 1.0, 0.0), 0.0);
  EXPECT_EQ(b(1.0, 0.0, 0.0), 0.0);
}

// The models the dispatch knows, found by probing it (its switch must name every
// enum value: -Werror=switch), against the table's rows: a value without a row,
// or a row the dispatch does not know, fails here. No hand-typed list of models.
TEST(FrictionRules, RegistrationTableCoversEveryModel) {
  std::vector<FrictionModel> dispatched;
  for (int v = 0; v < 256; ++v) {
    const auto model = static_cast<FrictionModel>(v);
    try {
      WithFrictionRule(model, 1.0, 0.5, [](auto) { return 0; });
      dispatched.push_back(model);
    } catch (const std::logic_error&) {
    }
  }
  ASSERT_EQ(dispatched.size(), std::size(kFrictionRules));
  for (std::size_t k = 0; k < dispatched.size(); ++k) {
    EXPECT_EQ(kFrictionRules[k].model, dispatched[k]) << kFrictionRules[k].keyword;
    const auto parsed = FrictionModelFromKeyword(kFrictionRules[k].keyword);
    ASSERT_TRUE(parsed.has_value()) << kFrictionRules[k].keyword;
    EXPECT_EQ(*parsed, dispatched[k]);
    EXPECT_STREQ(ToString(dispatched[k]), kFrictionRules[k].keyword);  // ToString reads the table
  }
  EXPECT_FALSE(FrictionModelFromKeyword("coulomb").has_value());
}

// The dispatch hands each model its own rule with mu and f_cl.
TEST(FrictionRules, DispatchGivesEachModelItsRule) {
  const auto mu_at = [](FrictionModel m, double fn, double mu_i, double mu_j) {
    return WithFrictionRule(m, 0.7, 0.5, [&](auto rule) { return rule(fn, mu_i, mu_j); });
  };
  EXPECT_EQ(mu_at(FrictionModel::kFrictionless, 1.0, 1.0, 1.0), 0.0);
  EXPECT_EQ(mu_at(FrictionModel::kConstant, 0.1, 0.0, 0.0), 0.7);
  EXPECT_EQ(mu_at(FrictionModel::kCriticalLoad, 0.4, 0.0, 0.0), 0.0);
  EXPECT_EQ(mu_at(FrictionModel::kCriticalLoad, 0.6, 0.0, 0.0), 0.7);
  EXPECT_EQ(mu_at(FrictionModel::kBinary, 1.0, 0.49, 1.0), 0.7);
}

}  // namespace
}  // namespace dst::contact
