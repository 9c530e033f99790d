#include "burrow/tunnel/straight_segments.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace burrow::tunnel {

namespace {

Eigen::Vector3d vec(const Vec3& v) {
  return {v[0], v[1], v[2]};
}

// Direction (principal axis, oriented from first to last sample), digging angle and the
// largest distance of a sample from the stretch's line.
TunnelSegment fit(std::span<const TunnelSample> samples, std::size_t first, std::size_t last) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::size_t i = first; i <= last; ++i)
    mean += vec(samples[i].position);
  mean /= double(last - first + 1);
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (std::size_t i = first; i <= last; ++i) {
    const Eigen::Vector3d d = vec(samples[i].position) - mean;
    scatter += d * d.transpose();
  }
  Eigen::Vector3d axis =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter).eigenvectors().col(2);
  if (axis.dot(vec(samples[last].position) - vec(samples[first].position)) < 0)
    axis = -axis;
  TunnelSegment s;
  s.first_sample = static_cast<std::uint32_t>(first);
  s.last_sample = static_cast<std::uint32_t>(last);
  s.start_arc_length = samples[first].arc_length;
  s.end_arc_length = samples[last].arc_length;
  s.direction = {axis.x(), axis.y(), axis.z()};
  s.digging_angle = std::asin(std::min(1.0, std::abs(axis.z())));
  for (std::size_t i = first; i <= last; ++i) {
    const Eigen::Vector3d d = vec(samples[i].position) - mean;
    s.max_deviation = std::max(s.max_deviation, (d - d.dot(axis) * axis).norm());
  }
  return s;
}

void split(std::span<const TunnelSample> samples, std::size_t a, std::size_t b, double tolerance,
           std::vector<std::size_t>& cuts) {
  if (b <= a + 1)
    return;
  const Eigen::Vector3d pa = vec(samples[a].position), pb = vec(samples[b].position);
  const Eigen::Vector3d chord = pb - pa;
  const double length = chord.norm();
  double worst = 0;
  std::size_t at = a;
  for (std::size_t i = a + 1; i < b; ++i) {
    const Eigen::Vector3d d = vec(samples[i].position) - pa;
    const double off = length > 0 ? d.cross(chord).norm() / length : d.norm();
    if (off > worst)
      worst = off, at = i;
  }
  if (worst <= tolerance)
    return;
  split(samples, a, at, tolerance, cuts);
  cuts.push_back(at);
  split(samples, at, b, tolerance, cuts);
}

}  // namespace

std::vector<std::size_t> douglas_peucker(std::span<const TunnelSample> samples, double tolerance) {
  if (samples.size() < 2)
    return std::vector<std::size_t>(samples.size(), 0);
  std::vector<std::size_t> cuts{0};
  split(samples, 0, samples.size() - 1, tolerance, cuts);
  cuts.push_back(samples.size() - 1);
  return cuts;
}

std::vector<TunnelSegment> straight_segments(std::span<const TunnelSample> samples,
                                             double tolerance, double min_length) {
  if (samples.size() < 2)
    return {};
  std::vector<std::size_t> cuts = douglas_peucker(samples, tolerance);
  // Merge stretches shorter than min_length into the neighbour closer in direction, the
  // shortest first, until none is left (or one stretch remains).
  for (;;) {
    if (cuts.size() <= 2)
      break;
    std::size_t shortest = 0;
    double shortest_length = min_length;
    for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
      const double l = samples[cuts[k + 1]].arc_length - samples[cuts[k]].arc_length;
      if (l < shortest_length)
        shortest_length = l, shortest = k + 1;
    }
    if (shortest == 0)
      break;
    const std::size_t k = shortest - 1;  // stretch k spans cuts[k] .. cuts[k + 1]
    const Eigen::Vector3d here = vec(fit(samples, cuts[k], cuts[k + 1]).direction);
    double before = -2, after = -2;
    if (k > 0)
      before = here.dot(vec(fit(samples, cuts[k - 1], cuts[k]).direction));
    if (k + 2 < cuts.size())
      after = here.dot(vec(fit(samples, cuts[k + 1], cuts[k + 2]).direction));
    // Merging with the previous stretch removes cut k; with the next, cut k + 1.
    cuts.erase(cuts.begin() + std::ptrdiff_t(before >= after ? k : k + 1));
  }
  std::vector<TunnelSegment> segments;
  for (std::size_t k = 0; k + 1 < cuts.size(); ++k)
    segments.push_back(fit(samples, cuts[k], cuts[k + 1]));
  return segments;
}

}  // namespace burrow::tunnel
