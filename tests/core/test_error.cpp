#include <gtest/gtest.h>

#include "popslam/core/error.h"

namespace popslam {

TEST(InputError, MessageNamesFileAndLine) {
  const InputError e("data/rgb.txt", 12, "malformed line");
  EXPECT_STREQ(e.what(), "data/rgb.txt:12: malformed line");
  EXPECT_EQ(e.line(), 12);
  const InputError no_line("calib.yaml", 0, "missing fx");
  EXPECT_STREQ(no_line.what(), "calib.yaml: missing fx");
}

TEST(InputError, RequireThrowsOnlyWhenFalse) {
  EXPECT_NO_THROW(require(true, "f", 1, "m"));
  EXPECT_THROW(require(false, "f", 1, "m"), InputError);
}

}  // namespace popslam
