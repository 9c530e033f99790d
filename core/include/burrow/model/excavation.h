#pragma once
// Which grains the ants removed, and when.

#include <cstdint>
#include <vector>

namespace burrow {

struct Excavation {
  static constexpr std::int32_t never_removed = -1;

  /// Frame indices of the time series that exist (gaps are frames that were not scanned).
  std::vector<std::int32_t> frame_indices;
  /// Minutes since the reference scan, one per entry of frame_indices.
  std::vector<double> frame_times_minutes;
  /// Per GrainTable row: the first frame at which the grain is gone, or never_removed.
  std::vector<std::int32_t> removal_frame;
  /// Per GrainTable row: true when the grain moved rather than vanished.
  std::vector<std::uint8_t> moved;

  [[nodiscard]] bool consistent() const {
    return frame_indices.size() == frame_times_minutes.size() &&
           moved.size() == removal_frame.size();
  }

  friend bool operator==(const Excavation&, const Excavation&) = default;
};

}  // namespace burrow
