// The common rules that the parameter structs' IsValid functions are built from.
#include "mrvs/common/param_error.h"

#include <gtest/gtest.h>

#include <cmath>

namespace mrvs {
namespace {

TEST(ParamError, TheCommonRules) {
  ParamError e;
  EXPECT_TRUE(CheckPositive(&e, "x", 1e-300));
  EXPECT_FALSE(CheckPositive(&e, "x", 0.0));
  EXPECT_EQ(e.Message(), "x = 0 must be positive");
  EXPECT_FALSE(CheckPositive(&e, "x", NAN));
  EXPECT_EQ(e.Message(), "x = nan must be positive");
  EXPECT_TRUE(CheckNonNegative(&e, "y", 0.0));
  EXPECT_FALSE(CheckNonNegative(&e, "y", -0.5));
  EXPECT_EQ(e.Message(), "y = -0.5 must be non-negative");
  EXPECT_TRUE(CheckRange(&e, "r", 0.1, 0.1, 10.0));
  EXPECT_TRUE(CheckRange(&e, "r", 10.0, 0.1, 10.0));
  EXPECT_FALSE(CheckRange(&e, "r", 10.5, 0.1, 10.0));
  EXPECT_EQ(e.Message(), "r = 10.5 must lie in [0.1, 10]");
  EXPECT_FALSE(CheckRange(&e, "n", 0, 1, 8));
  EXPECT_EQ(e.Message(), "n = 0 must lie in [1, 8]");
  EXPECT_TRUE(CheckPositive(&e, "p", {1.0, 2.0}));
  EXPECT_FALSE(CheckPositive(&e, "p", {1.0, 0.0}));
  EXPECT_EQ(e.Message(), "p = [1, 0] must hold two positive values");
  EXPECT_FALSE(CheckNonNegative(&e, "q", {-1.0, 0.0}));
  EXPECT_EQ(e.Message(), "q = [-1, 0] must hold two non-negative values");
  EXPECT_EQ(e.field, "q");
  EXPECT_EQ(e.value, "[-1, 0]");
  EXPECT_EQ(e.rule, "must hold two non-negative values");
}

TEST(ParamError, ANullErrorOnlyAnswers) {
  EXPECT_FALSE(CheckPositive(nullptr, "x", -1.0));
  EXPECT_FALSE(Broken(nullptr, "x", "1", "must be 2"));
  ParamError e;
  EXPECT_FALSE(Broken(&e, "model", "pid", "must be one of: a, b"));
  EXPECT_EQ(e.Message(), "model = pid must be one of: a, b");
}

}  // namespace
}  // namespace mrvs
