// Error statistics (core/error_stats.h) with numpy's conventions.
#include <gtest/gtest.h>

#include <cmath>

#include "popslam/core/error.h"
#include "popslam/core/error_stats.h"

namespace popslam {
namespace {

TEST(ErrorStats, NumpyConventions) {
  const ErrorStats s = compute_error_stats({4, 1, 3, 2});
  EXPECT_DOUBLE_EQ(s.rmse, std::sqrt(7.5));
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_DOUBLE_EQ(s.median, 2.5);             // mean of the two middle values
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(1.25));    // population std (numpy ddof = 0)
  EXPECT_EQ(s.min, 1);
  EXPECT_EQ(s.max, 4);
  EXPECT_EQ(compute_error_stats({3, 1, 2}).median, 2);
  EXPECT_THROW(compute_error_stats({}), Error);
}

}  // namespace
}  // namespace popslam
