#include "burrow/analysis/evaluate.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <numbers>
#include <unordered_map>

#include "burrow/error.h"
#include "burrow/io/volume_io.h"

namespace burrow::analysis {

namespace fs = std::filesystem;

namespace {

double median(std::vector<double> v) {
  if (v.empty())
    return 0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  if (v.size() % 2 == 1)
    return *mid;
  return 0.5 * (*mid + *std::max_element(v.begin(), mid));
}

struct LabelSums {
  std::uint64_t count = 0;
  double x = 0, y = 0, z = 0;
};

std::unique_ptr<io::VolumeReader> open_labels(const fs::path& path) {
  io::ReadOptions options;
  options.hdf5_dataset = "labels";  // truth.h5; other HDF5 label files use the same name
  auto reader = io::open_volume(path, options);
  if (reader->info().type != VoxelType::uint32) {
    throw FileError("'" + path.string() + "': labels must be uint32, found " +
                    voxel_type_name(reader->info().type));
  }
  return reader;
}

}  // namespace

SegmentationMetrics evaluate_segmentation(const fs::path& predicted_path,
                                          const fs::path& truth_path, Progress progress) {
  auto predicted = open_labels(predicted_path);
  auto truth = open_labels(truth_path);
  const Index3 dims = truth->info().dims;
  if (predicted->info().dims != dims) {
    const auto& d = predicted->info().dims;
    throw FileError("'" + predicted_path.string() + "': " + std::to_string(d[0]) + "×" +
                    std::to_string(d[1]) + "×" + std::to_string(d[2]) +
                    " labels, but the truth is " + std::to_string(dims[0]) + "×" +
                    std::to_string(dims[1]) + "×" + std::to_string(dims[2]));
  }
  const std::size_t plane = static_cast<std::size_t>(dims[0] * dims[1]);
  std::vector<std::uint32_t> p_slice(plane), t_slice(plane);
  std::unordered_map<std::uint64_t, std::uint64_t> overlap;  // (p << 32 | t) → voxels
  std::unordered_map<std::uint32_t, LabelSums> p_sums, t_sums;
  progress.begin_step("comparing labels");
  for (std::int64_t z = 0; z < dims[2]; ++z) {
    progress.check_cancelled();
    predicted->read_slice(z, std::as_writable_bytes(std::span(p_slice)));
    truth->read_slice(z, std::as_writable_bytes(std::span(t_slice)));
    for (std::size_t v = 0; v < plane; ++v) {
      const std::uint32_t p = p_slice[v], t = t_slice[v];
      const double x = double(v % static_cast<std::size_t>(dims[0])),
                   y = double(v / static_cast<std::size_t>(dims[0]));
      if (p != 0) {
        auto& s = p_sums[p];
        ++s.count, s.x += x, s.y += y, s.z += double(z);
      }
      if (t != 0) {
        auto& s = t_sums[t];
        ++s.count, s.x += x, s.y += y, s.z += double(z);
      }
      if (p != 0 && t != 0)
        ++overlap[(std::uint64_t(p) << 32) | t];
    }
    progress.update(double(z + 1) / double(dims[2]));
  }

  SegmentationMetrics m;
  m.truth_grains = t_sums.size();
  m.predicted_grains = p_sums.size();
  std::unordered_map<std::uint32_t, double> best_iou;
  std::unordered_map<std::uint32_t, int> covering;  // truth → predicted labels covering ≥ 10 %
  std::unordered_map<std::uint32_t, std::vector<std::uint32_t>>
      covers;  // predicted → truths covered ≥ 10 %
  std::vector<double> centroid_errors, volume_errors;
  for (const auto& [key, both] : overlap) {
    const auto p = static_cast<std::uint32_t>(key >> 32),
               t = static_cast<std::uint32_t>(key & 0xFFFFFFFFu);
    const LabelSums& sp = p_sums[p];
    const LabelSums& st = t_sums[t];
    const double iou = double(both) / double(sp.count + st.count - both);
    best_iou[t] = std::max(best_iou[t], iou);
    if (double(both) >= 0.1 * double(st.count)) {
      ++covering[t];
      covers[p].push_back(t);
    }
    if (iou >= 0.5) {
      ++m.matched;
      const double dx = sp.x / double(sp.count) - st.x / double(st.count);
      const double dy = sp.y / double(sp.count) - st.y / double(st.count);
      const double dz = sp.z / double(sp.count) - st.z / double(st.count);
      centroid_errors.push_back(std::sqrt(dx * dx + dy * dy + dz * dz));
      volume_errors.push_back(std::abs(double(sp.count) - double(st.count)) / double(st.count));
    }
  }
  std::vector<double> ious;
  for (const auto& [t, s] : t_sums)
    ious.push_back(best_iou.count(t) ? best_iou[t] : 0.0);
  std::size_t split = 0;
  for (const auto& [t, n] : covering)
    split += n >= 2 ? 1 : 0;
  std::unordered_map<std::uint32_t, bool> merged;
  for (const auto& [p, truths] : covers) {
    if (truths.size() >= 2) {
      for (auto t : truths)
        merged[t] = true;
    }
  }
  const auto n_truth = double(std::max<std::size_t>(1, m.truth_grains));
  m.precision = m.predicted_grains > 0 ? double(m.matched) / double(m.predicted_grains) : 0;
  m.recall = m.truth_grains > 0 ? double(m.matched) / double(m.truth_grains) : 0;
  m.f1 = m.precision + m.recall > 0 ? 2 * m.precision * m.recall / (m.precision + m.recall) : 0;
  m.median_iou = median(ious);
  m.split_fraction = double(split) / n_truth;
  m.merged_fraction = double(merged.size()) / n_truth;
  m.median_centroid_error_voxels = median(centroid_errors);
  m.median_volume_error = median(volume_errors);
  return m;
}

namespace {

std::vector<std::int64_t> match_to_truth(const std::vector<Vec3>& centroids, const GrainTable& t) {
  std::vector<std::int64_t> match(centroids.size(), -1);
  if (t.size() == 0)
    return match;
  // Nearest truth centroid on a cell grid of the largest truth radius.
  const double cell = *std::max_element(t.radius.begin(), t.radius.end());
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> bins;
  auto key = [&](const Vec3& x, int dx, int dy, int dz) {
    const auto ix = static_cast<std::int64_t>(std::floor(x[0] / cell)) + dx;
    const auto iy = static_cast<std::int64_t>(std::floor(x[1] / cell)) + dy;
    const auto iz = static_cast<std::int64_t>(std::floor(x[2] / cell)) + dz;
    return (std::uint64_t(ix & 0x1FFFFF) << 42) | (std::uint64_t(iy & 0x1FFFFF) << 21) |
           std::uint64_t(iz & 0x1FFFFF);
  };
  for (std::size_t r = 0; r < t.size(); ++r)
    bins[key(t.centroid[r], 0, 0, 0)].push_back(static_cast<std::uint32_t>(r));
  for (std::size_t g = 0; g < centroids.size(); ++g) {
    const Vec3& x = centroids[g];
    double best = std::numeric_limits<double>::infinity();
    std::int64_t best_row = -1;
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const auto it = bins.find(key(x, dx, dy, dz));
          if (it == bins.end())
            continue;
          for (const auto r : it->second) {
            const Vec3& c = t.centroid[r];
            const double d = std::hypot(x[0] - c[0], x[1] - c[1], x[2] - c[2]);
            if (d < best)
              best = d, best_row = r;
          }
        }
    if (best_row >= 0 && best <= 0.5 * t.radius[static_cast<std::size_t>(best_row)])
      match[g] = best_row;
  }
  return match;
}

}  // namespace

RemovalMetrics evaluate_removal(const GrainTable& grains, const Excavation& excavation,
                                const synth::ExperimentTruth& truth) {
  if (excavation.removal_frame.size() != grains.size()) {
    throw ParameterError("evaluate: the project's removal frames (" +
                         std::to_string(excavation.removal_frame.size()) +
                         ") do not match its grains (" + std::to_string(grains.size()) + ")");
  }
  const GrainTable& t = truth.grains;
  RemovalMetrics m;
  if (t.size() == 0)
    return m;
  const std::vector<std::int64_t> match = match_to_truth(grains.centroid, t);
  std::size_t exact = 0, off_by_one = 0, missed = 0, kept = 0;
  for (std::size_t g = 0; g < grains.size(); ++g) {
    const std::int64_t best_row = match[g];
    if (best_row < 0)
      continue;
    ++m.matched_grains;
    const int truth_frame = truth.removal_frame[static_cast<std::size_t>(best_row)];
    const int found = excavation.removal_frame[g];
    if (truth_frame >= 0) {
      ++m.truth_removed;
      if (found == truth_frame)
        ++exact;
      else if (found >= 0 && std::abs(found - truth_frame) == 1)
        ++off_by_one;
      else if (found < 0)
        ++missed;
    } else {
      ++kept;
      if (found >= 0)
        ++m.false_removals;
    }
  }
  const auto removed = double(std::max<std::size_t>(1, m.truth_removed));
  m.exact_fraction = double(exact) / removed;
  m.off_by_one_fraction = double(off_by_one) / removed;
  m.missed_fraction = double(missed) / removed;
  m.false_removal_fraction = kept > 0 ? double(m.false_removals) / double(kept) : 0;
  return m;
}

RegistrationMetrics evaluate_registration(const std::vector<Scan>& scans,
                                          const synth::ExperimentTruth& truth) {
  RegistrationMetrics m;
  const auto apply = [](const RigidTransform& t, const Vec3& x) {
    const Eigen::Quaterniond q(t.rotation[0], t.rotation[1], t.rotation[2], t.rotation[3]);
    return Eigen::Vector3d(q.normalized() * Eigen::Vector3d(x[0], x[1], x[2]) +
                           Eigen::Vector3d(t.translation[0], t.translation[1], t.translation[2]));
  };
  for (const Scan& scan : scans) {
    if (scan.role != ScanRole::frame)
      continue;
    const auto it =
        std::find(truth.frame_indices.begin(), truth.frame_indices.end(), scan.frame_index);
    const auto k = static_cast<std::size_t>(it - truth.frame_indices.begin());
    if (it == truth.frame_indices.end() || k >= truth.frame_to_reference.size() ||
        truth.grains.size() == 0)
      continue;
    // Both transforms map frame coordinates to the reference; compare them at the grains
    // (expressed in the frame through the true transform's inverse).
    const RigidTransform& true_t = truth.frame_to_reference[k];
    const Eigen::Quaterniond tq(true_t.rotation[0], true_t.rotation[1], true_t.rotation[2],
                                true_t.rotation[3]);
    double sum = 0;
    for (const Vec3& c : truth.grains.centroid) {
      const Eigen::Vector3d x_frame =
          tq.normalized().conjugate() *
          (Eigen::Vector3d(c[0], c[1], c[2]) -
           Eigen::Vector3d(true_t.translation[0], true_t.translation[1], true_t.translation[2]));
      const Vec3 xf{x_frame.x(), x_frame.y(), x_frame.z()};
      sum += (apply(scan.to_reference, xf) - apply(true_t, xf)).squaredNorm();
    }
    const double error = std::sqrt(sum / double(truth.grains.size())) / truth.lr_voxel;
    m.error_voxels.push_back(error);
    m.max_error_voxels = std::max(m.max_error_voxels, error);
    m.mean_error_voxels += error;
    ++m.frames;
  }
  if (m.frames > 0)
    m.mean_error_voxels /= double(m.frames);
  return m;
}

namespace {

// Distance from x to a polyline, and the index of the nearest segment.
std::pair<double, std::size_t> distance_to_polyline(const std::vector<Vec3>& v, const Vec3& x) {
  double best = std::numeric_limits<double>::infinity();
  std::size_t segment = 0;
  for (std::size_t k = 1; k < v.size(); ++k) {
    const Vec3& a = v[k - 1];
    const Vec3& b = v[k];
    const double ab[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const double ax[3] = {x[0] - a[0], x[1] - a[1], x[2] - a[2]};
    const double l2 = ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2];
    const double s =
        l2 > 0 ? std::clamp((ax[0] * ab[0] + ax[1] * ab[1] + ax[2] * ab[2]) / l2, 0.0, 1.0) : 0.0;
    const double d = std::hypot(ax[0] - s * ab[0], ax[1] - s * ab[1], ax[2] - s * ab[2]);
    if (d < best)
      best = d, segment = k - 1;
  }
  return {best, segment};
}

}  // namespace

TunnelMetrics evaluate_tunnels(const std::vector<Tunnel>& tunnels,
                               const synth::ExperimentTruth& truth, double grain_diameter,
                               const std::vector<double>& tube_radii) {
  assert(tube_radii.empty() || tube_radii.size() == tunnels.size());
  TunnelMetrics m;
  m.truth_tunnels = truth.tunnels.size();
  m.project_tunnels = tunnels.size();
  std::vector<bool> used(tunnels.size(), false);
  double rms_sum = 0, angle_sum = 0, radius_sum = 0, moment_sum = 0, wall_sum = 0, tube_sum = 0,
         degenerate_sum = 0;
  std::size_t angle_samples = 0;
  for (const synth::TunnelTruth& tt : truth.tunnels) {
    double best_rms = std::numeric_limits<double>::infinity();
    std::size_t best = tunnels.size();
    for (std::size_t p = 0; p < tunnels.size(); ++p) {
      if (used[p] || tunnels[p].samples.empty())
        continue;
      double sum = 0;
      for (const auto& s : tunnels[p].samples) {
        const double d = distance_to_polyline(tt.vertices, s.position).first;
        sum += d * d;
      }
      const double rms = std::sqrt(sum / double(tunnels[p].samples.size()));
      if (rms < best_rms)
        best_rms = rms, best = p;
    }
    if (best == tunnels.size() || best_rms > grain_diameter)
      continue;
    used[best] = true;
    ++m.found;
    rms_sum += best_rms;
    double radius = 0, moment = 0, wall = 0;
    std::size_t hulls = 0, moments = 0, walls = 0;
    for (const auto& s : tunnels[best].samples) {
      const auto segment = distance_to_polyline(tt.vertices, s.position).second;
      angle_sum += std::abs(s.digging_angle - tt.segment_digging_angles[segment]);
      ++angle_samples;
      if (s.radius > 0) {
        radius += s.radius;
        ++hulls;
      }
      if (s.moment_radius > 0) {
        moment += s.moment_radius;
        ++moments;
      }
      if (s.wall_radius > 0) {
        wall += s.wall_radius;
        ++walls;
      }
    }
    const auto samples = double(tunnels[best].samples.size());
    degenerate_sum += 1 - double(hulls) / samples;
    radius_sum +=
        std::abs(radius / double(std::max<std::size_t>(1, hulls)) - tt.radius) / tt.radius;
    moment_sum +=
        std::abs(moment / double(std::max<std::size_t>(1, moments)) - tt.radius) / tt.radius;
    wall_sum += std::abs(wall / double(std::max<std::size_t>(1, walls)) - tt.radius) / tt.radius;
    if (!tube_radii.empty())
      tube_sum += std::abs(tube_radii[best] - tt.radius) / tt.radius;
  }
  for (bool u : used)
    m.invented += u ? 0 : 1;
  if (m.found > 0) {
    m.centreline_rms_mm = rms_sum / double(m.found) * 1e3;
    m.radius_error = radius_sum / double(m.found);
    m.moment_radius_error = moment_sum / double(m.found);
    m.wall_radius_error = wall_sum / double(m.found);
    m.tube_radius_error = tube_sum / double(m.found);
    m.degenerate_sections = degenerate_sum / double(m.found);
  }
  if (angle_samples > 0)
    m.digging_angle_error_deg = angle_sum / double(angle_samples) * 180 / std::numbers::pi;
  return m;
}

}  // namespace burrow::analysis

namespace burrow::analysis {

namespace {

double median_of(std::vector<double> v) {
  if (v.empty())
    return 0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

}  // namespace

GrainMetrics evaluate_grains(const Project& project, const synth::ExperimentTruth& truth) {
  GrainMetrics m;
  const GrainTable& t = truth.grains;
  const std::vector<std::int64_t> match = match_to_truth(project.grains.centroid, t);
  double coordination = 0, truth_coordination = 0;
  for (std::size_t g = 0; g < project.grains.size(); ++g) {
    if (match[g] < 0)
      continue;
    ++m.matched_grains;
    coordination += project.grains.coordination[g];
    truth_coordination += t.coordination[static_cast<std::size_t>(match[g])];
  }
  if (m.matched_grains > 0) {
    m.mean_coordination = coordination / double(m.matched_grains);
    m.truth_mean_coordination = truth_coordination / double(m.matched_grains);
  }
  const AvatarSet& a = project.avatars;
  m.avatars = a.size();
  const std::vector<std::int64_t> avatar_match = match_to_truth(a.center_of_mass, t);
  std::vector<double> volume_error, centre_error, radius_error;
  const double density = project.parameters.dem.density;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (avatar_match[i] < 0)
      continue;
    const auto r = static_cast<std::size_t>(avatar_match[i]);
    ++m.matched_avatars;
    volume_error.push_back(std::abs(a.mass[i] / density - t.volume[r]) / t.volume[r]);
    const Vec3& c = a.center_of_mass[i];
    centre_error.push_back(
        std::hypot(c[0] - t.centroid[r][0], c[1] - t.centroid[r][1], c[2] - t.centroid[r][2]) /
        truth.hr_voxel);
    radius_error.push_back(std::abs(a.bounding_radius[i] - t.radius[r]) / t.radius[r]);
  }
  m.median_avatar_volume_error = median_of(volume_error);
  m.median_avatar_centre_error_voxels = median_of(centre_error);
  m.median_bounding_radius_error = median_of(radius_error);
  return m;
}

}  // namespace burrow::analysis
