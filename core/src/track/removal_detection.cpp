#include "burrow/track/removal_detection.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "burrow/error.h"
#include "burrow/model/excavation.h"
#include "parallel.h"

namespace burrow::track {

namespace {

double median(std::vector<double> v) {
  if (v.empty())
    return std::numeric_limits<double>::quiet_NaN();
  const auto mid = v.begin() + std::ptrdiff_t(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

}  // namespace

std::vector<float> core_means(const ReferenceModel& model, const FrameSampler& frame) {
  const std::size_t grains = model.core_offset.size() - 1;
  std::vector<float> means(grains, std::numeric_limits<float>::quiet_NaN());
  parallel::for_each(tbb::blocked_range<std::size_t>(0, grains, 256),
                     [&](const tbb::blocked_range<std::size_t>& range) {
                       for (std::size_t r = range.begin(); r != range.end(); ++r) {
                         double sum = 0;
                         std::size_t inside = 0;
                         const std::size_t begin = model.core_offset[r],
                                           end = model.core_offset[r + 1];
                         for (std::size_t p = begin; p < end; ++p) {
                           const float g = frame.at(model.point(model.core_points[p]));
                           if (!std::isnan(g)) {
                             sum += g;
                             ++inside;
                           }
                         }
                         if (2 * inside >= end - begin && inside > 0)
                           means[r] = static_cast<float>(sum / double(inside));
                       }
                     });
  return means;
}

GreyLevels measure_grey_levels(const ReferenceModel& model, const FrameSampler& frame,
                               std::span<const float> core_mean, const std::string& frame_name) {
  std::vector<double> pore;
  pore.reserve(model.pore_points.size());
  for (const auto& x : model.pore_points)
    if (const float g = frame.at(x); !std::isnan(g))
      pore.push_back(g);
  std::vector<double> cores;
  for (const float m : core_mean)
    if (!std::isnan(m))
      cores.push_back(m);
  GreyLevels levels;
  levels.pore = median(std::move(pore));
  if (!cores.empty()) {
    std::vector<double> sorted = cores;
    std::sort(sorted.begin(), sorted.end());
    const double p90 = sorted[static_cast<std::size_t>(0.9 * double(sorted.size() - 1))];
    const double halfway = 0.5 * (levels.pore + p90);
    std::vector<double> bright;
    for (const double m : cores)
      if (m > halfway)
        bright.push_back(m);
    levels.solid = median(std::move(bright));
  }
  if (!std::isfinite(levels.pore) || !std::isfinite(levels.solid) ||
      !(levels.solid - levels.pore > 1e-6 * std::max(1.0, std::abs(levels.solid))))
    throw FileError("'" + frame_name + "': pore grey " + std::to_string(levels.pore) +
                    " and solid grey " + std::to_string(levels.solid) +
                    " where the reference has pores and grains; expected the grains brighter "
                    "than the pores (is it a frame of this sample?)");
  return levels;
}

std::vector<std::int32_t> removal_frames(std::span<const std::int32_t> frame_indices,
                                         const std::vector<std::vector<float>>& normalised,
                                         const RemovalParameters& parameters) {
  const std::size_t grains = normalised.empty() ? 0 : normalised.front().size();
  std::vector<std::int32_t> removal(grains, Excavation::never_removed);
  const auto gone = [&](std::size_t f, std::size_t r) {
    const float m = normalised[f][r];
    return !std::isnan(m) && m < parameters.grey_threshold;
  };
  for (std::size_t r = 0; r < grains; ++r)
    for (std::size_t f = 0; f < normalised.size(); ++f) {
      if (!gone(f, r))
        continue;
      if (parameters.confirm_next_frame) {
        // The next frame that imaged the grain must agree.
        std::size_t next = f + 1;
        while (next < normalised.size() && std::isnan(normalised[next][r]))
          ++next;
        if (next < normalised.size() && !gone(next, r))
          continue;
      }
      removal[r] = frame_indices[f];
      break;
    }
  return removal;
}

}  // namespace burrow::track
