#include <gtest/gtest.h>

#include <thread>
#include <vector>

#include "burrow/error.h"
#include "burrow/progress.h"

namespace burrow {
namespace {

struct RecordingSink : ProgressSink {
  std::vector<ProgressEvent> events;
  void on_progress(const ProgressEvent& e) override { events.push_back(e); }
};

TEST(Progress, SubRangesMapOntoTheWhole) {
  RecordingSink sink;
  Progress progress(&sink, CancelToken{});
  Progress second_half = progress.sub_range(0.5, 1.0);
  second_half.begin_step("second");
  second_half.update(1.0);
  Progress quarter = second_half.sub_range(0.0, 0.5);
  quarter.update(1.0);
  ASSERT_EQ(sink.events.size(), 3u);
  EXPECT_EQ(sink.events[0].step, "second");
  EXPECT_DOUBLE_EQ(sink.events[0].fraction, 0.5);
  EXPECT_DOUBLE_EQ(sink.events[1].fraction, 1.0);
  EXPECT_DOUBLE_EQ(sink.events[2].fraction, 0.75);
}

TEST(Progress, UpdatesAreThrottledButTheLastIsAlwaysReported) {
  RecordingSink sink;
  Progress progress(&sink, CancelToken{});
  progress.begin_step("loop");
  for (int i = 0; i < 10000; ++i) {
    progress.update(i / 10000.0);
  }
  progress.update(1.0);
  EXPECT_LT(sink.events.size(), 100u);
  EXPECT_DOUBLE_EQ(sink.events.back().fraction, 1.0);
}

TEST(Progress, CancellationCrossesThreads) {
  CancelToken token;
  Progress progress(nullptr, token);
  EXPECT_NO_THROW(progress.check_cancelled());
  std::thread other([copy = token] { copy.request(); });
  other.join();
  EXPECT_TRUE(progress.cancelled());
  EXPECT_THROW(progress.check_cancelled(), Cancelled);
  EXPECT_THROW(progress.sub_range(0, 0.1).check_cancelled(), Cancelled);
}

TEST(Progress, DefaultProgressReportsNowhereAndNeverCancels) {
  Progress progress;
  progress.begin_step("x");
  progress.update(0.5);
  EXPECT_NO_THROW(progress.check_cancelled());
}

}  // namespace
}  // namespace burrow
