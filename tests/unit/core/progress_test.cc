#include "shared/core/progress.h"

#include <sstream>

#include <gtest/gtest.h>

namespace longmap::core {
namespace {

TEST(Progress, PeriodicLinesWithRateAndEtaWhenNotATerminal) {
  ManualClock clock(0);
  std::ostringstream out;
  ProgressReporter progress({.label = "frames", .total = 100, .line_interval_s = 1.0}, &out, false,
                            &clock);
  clock.AdvanceNs(kNsPerSecond / 2);
  progress.Update(10);
  EXPECT_EQ(out.str(), "");  // before the interval: nothing
  clock.AdvanceNs(kNsPerSecond / 2);
  progress.Update(20);  // 20 frames in 1 s: 20/s, 80 left: ETA 4 s
  EXPECT_EQ(out.str(), "frames: 20/100 (20%) 20.0/s ETA 4.0s\n");
  clock.AdvanceNs(kNsPerSecond);
  progress.Update(100);
  progress.Finish("3 lost");
  EXPECT_EQ(out.str(),
            "frames: 20/100 (20%) 20.0/s ETA 4.0s\n"
            "frames: 100/100 (100%) 50.0/s ETA 0.0s\n"
            "frames: 100 in 2.0s (50.0/s), 3 lost\n");
}

TEST(Progress, BarOnATerminalRedrawsInPlace) {
  ManualClock clock(0);
  std::ostringstream out;
  ProgressReporter progress({.label = "vertices", .total = 10}, &out, true, &clock);
  clock.AdvanceNs(kNsPerSecond);
  progress.Update(5);
  EXPECT_NE(out.str().find("\r\033[K[###############...............] vertices: 5/10"),
            std::string::npos)
      << out.str();
}

TEST(Progress, FinishOnceEvenFromDestructor) {
  ManualClock clock(0);
  std::ostringstream out;
  {
    ProgressReporter progress({.label = "items"}, &out, false, &clock);
    progress.Add(3);
  }
  EXPECT_EQ(out.str(), "items: 3 in 0.0s (0.0/s)\n");
}

}  // namespace
}  // namespace longmap::core
