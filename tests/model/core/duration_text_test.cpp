#include "model/core/duration_text.h"

#include <gtest/gtest.h>

#include <limits>

namespace n3dmm {
namespace {

TEST(DurationText, MinutesAndSecondsBelowAnHourHoursAndMinutesFromOne) {
  EXPECT_EQ(durationText(0.4), "0m00s");
  EXPECT_EQ(durationText(59.5), "1m00s");
  EXPECT_EQ(durationText(185), "3m05s");
  EXPECT_EQ(durationText(3599.4), "59m59s");
  EXPECT_EQ(durationText(3600), "1h00m");
  EXPECT_EQ(durationText(3725), "1h02m");
  EXPECT_EQ(durationText(90061), "25h01m");
}

TEST(DurationText, NoEstimateYetShowsADash) {
  EXPECT_EQ(durationText(0), "-");
  EXPECT_EQ(durationText(-5), "-");
  EXPECT_EQ(durationText(std::numeric_limits<double>::quiet_NaN()), "-");
  EXPECT_EQ(durationText(std::numeric_limits<double>::infinity()), "-");
}

}  // namespace
}  // namespace n3dmm
