#pragma once
// The angle of repose of a pile of grains, measured as the paper's SI does it (notes/
// science.md §4, validation (a)): vertical sections through the pile's axis, rotated about
// z; in each, the centroids near the plane projected onto it, their convex hull, and a
// least-squares line on each flank of the hull; the angle of that line with the horizontal.

#include <array>
#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include "burrow/model/types.h"
#include "burrow/tunnel/cross_section.h"

namespace burrow::analysis {

struct ReposeOptions {
  /// Sections over half a turn (each has two flanks): azimuths k·π/sections.
  int sections = 18;
  /// Centroids within this distance of a section's plane are projected onto it (m);
  /// 0 picks 1.5 × the median nearest-neighbour distance of the centroids.
  double slab_half_width_m = 0;
  /// The pile's vertical axis (x, y in m); unset: the mean of the centroids.
  std::optional<std::array<double, 2>> axis_xy;
  /// The flank is fitted between these fractions of the pile's height above its lowest
  /// centroid, leaving out the rounded top and the toe.
  double lower_fraction = 0.15;
  double upper_fraction = 0.85;
};

/// One section: in-plane coordinates (s, z) with s the signed horizontal distance from the
/// axis along (cos azimuth, sin azimuth) and z the height (m).
struct ReposeSection {
  double azimuth_rad = 0;
  std::vector<tunnel::Point2> points;  ///< projected centroids
  std::vector<tunnel::Point2> hull;    ///< their convex hull, counter-clockwise
  /// Flank 0 is s < 0, flank 1 is s > 0: the line z = intercept + slope·s fitted to points
  /// spaced evenly along the hull's upper boundary within the height band.
  std::array<double, 2> slope{0, 0};
  std::array<double, 2> intercept{0, 0};
  std::array<std::size_t, 2> fitted_points{0, 0};
  std::array<double, 2> angle_rad{0, 0};  ///< atan |slope|; NaN when a flank had < 3 points
};

struct ReposeMeasurement {
  std::array<double, 2> axis_xy{0, 0};  ///< m
  double base_z = 0, top_z = 0;         ///< m, lowest and highest centroid
  double slab_half_width_m = 0;         ///< as used
  std::vector<ReposeSection> sections;
  double mean_angle_rad = 0;  ///< over every flank that was fitted
  double std_angle_rad = 0;   ///< sample standard deviation over those flanks
  std::size_t flanks = 0;     ///< flanks fitted
};

/// Measures the angle of repose of the pile whose grains have `centroids` (m, z up). A
/// cone of grains of half-angle α gives 90° − α. Throws ParameterError for fewer than 10
/// centroids, NaN, sections < 1 or a height band outside 0 ≤ lower < upper ≤ 1.
[[nodiscard]] ReposeMeasurement measure_angle_of_repose(std::span<const Vec3> centroids,
                                                        const ReposeOptions& options = {});

/// One section of `centroids` at `azimuth_rad` (what measure_angle_of_repose does for each).
[[nodiscard]] ReposeSection repose_section(std::span<const Vec3> centroids,
                                           const ReposeMeasurement& frame, double azimuth_rad,
                                           const ReposeOptions& options);

}  // namespace burrow::analysis
