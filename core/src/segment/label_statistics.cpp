#include "burrow/segment/label_statistics.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>

#include "burrow/error.h"

namespace burrow::segment {

struct LabelStatistics::Accumulator {
  std::int64_t count = 0;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();  // Σ x xᵀ
  std::array<std::int64_t, 6> box{INT64_MAX, INT64_MAX, INT64_MAX, INT64_MIN, INT64_MIN, INT64_MIN};
};

LabelStatistics::LabelStatistics(Index3 dims, Vec3 spacing, Vec3 origin, double density)
    : dims_(dims), spacing_(spacing), origin_(origin), density_(density) {}

LabelStatistics::~LabelStatistics() = default;

void LabelStatistics::add_moments(std::span<const std::uint32_t> slab, std::int64_t z_begin) {
  assert(!finished_);
  const std::int64_t nx = dims_[0], ny = dims_[1];
  const std::int64_t slices = static_cast<std::int64_t>(slab.size()) / (nx * ny);
  for (std::int64_t k = 0; k < slices; ++k) {
    const std::int64_t z = z_begin + k;
    for (std::int64_t j = 0; j < ny; ++j) {
      const std::uint32_t* row = slab.data() + (k * ny + j) * nx;
      for (std::int64_t i = 0; i < nx; ++i) {
        const std::uint32_t label = row[i];
        if (label == 0)
          continue;
        auto [it, inserted] = row_of_.try_emplace(label, acc_.size());
        if (inserted) {
          acc_.emplace_back();
          ids_.push_back(label);
        }
        Accumulator& a = acc_[it->second];
        const Eigen::Vector3d x(origin_[0] + double(i) * spacing_[0],
                                origin_[1] + double(j) * spacing_[1],
                                origin_[2] + double(z) * spacing_[2]);
        ++a.count;
        a.sum += x;
        a.second.noalias() += x * x.transpose();
        const std::array<std::int64_t, 3> ijk{i, j, z};
        for (int d = 0; d < 3; ++d) {
          a.box[d] = std::min(a.box[d], ijk[d]);
          a.box[d + 3] = std::max(a.box[d + 3], ijk[d]);
        }
      }
    }
  }
}

void LabelStatistics::finish_moments() {
  std::vector<std::size_t> order(ids_.size());
  for (std::size_t r = 0; r < order.size(); ++r)
    order[r] = r;
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return ids_[a] < ids_[b]; });
  const Eigen::Vector3d spacing(spacing_[0], spacing_[1], spacing_[2]);
  const double voxel_volume = spacing.prod();
  table_.resize(ids_.size());
  for (std::size_t r = 0; r < order.size(); ++r) {
    const Accumulator& a = acc_[order[r]];
    const double n = double(a.count);
    const Eigen::Vector3d c = a.sum / n;
    const Eigen::Matrix3d covariance = a.second / n - c * c.transpose();
    const double mass = density_ * voxel_volume * n;
    Eigen::Matrix3d inertia =
        mass * (covariance.trace() * Eigen::Matrix3d::Identity() - covariance);
    const Eigen::Vector3d s2 = spacing.cwiseProduct(spacing);
    inertia += mass / 12.0 *
               Eigen::Vector3d(s2.y() + s2.z(), s2.x() + s2.z(), s2.x() + s2.y())
                   .asDiagonal()
                   .toDenseMatrix();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(inertia);
    Eigen::Matrix3d axes = eigen.eigenvectors();
    if (axes.determinant() < 0)
      axes.col(2) = -axes.col(2);
    const Eigen::Quaterniond q(axes);
    table_.id[r] = ids_[order[r]];
    table_.voxel_count[r] = a.count;
    table_.volume[r] = voxel_volume * n;
    table_.centroid[r] = {c.x(), c.y(), c.z()};
    table_.principal_inertia[r] = {eigen.eigenvalues()[0], eigen.eigenvalues()[1],
                                   eigen.eigenvalues()[2]};
    table_.orientation[r] = {q.w(), q.x(), q.y(), q.z()};
    table_.equivalent_radius[r] = std::cbrt(3.0 * table_.volume[r] / (4.0 * std::numbers::pi));
    table_.bounding_box[r] = a.box;
    table_.flags[r] = (a.box[2] == 0 ? grain_cut_by_bottom : 0u) |
                      (a.box[5] == dims_[2] - 1 ? grain_cut_by_top : 0u);
  }
  // From here on row_of_ maps a label to its table row.
  for (std::size_t r = 0; r < order.size(); ++r)
    row_of_[ids_[order[r]]] = r;
  max_distance_.assign(ids_.size(), 0.0);
  acc_.clear();
  finished_ = true;
}

void LabelStatistics::add_radii(std::span<const std::uint32_t> slab, std::int64_t z_begin) {
  assert(finished_);
  const std::int64_t nx = dims_[0], ny = dims_[1];
  const std::int64_t slices = static_cast<std::int64_t>(slab.size()) / (nx * ny);
  std::uint32_t last_label = 0;
  std::size_t last_row = 0;
  for (std::int64_t k = 0; k < slices; ++k) {
    const double z = origin_[2] + double(z_begin + k) * spacing_[2];
    for (std::int64_t j = 0; j < ny; ++j) {
      const std::uint32_t* row = slab.data() + (k * ny + j) * nx;
      const double y = origin_[1] + double(j) * spacing_[1];
      for (std::int64_t i = 0; i < nx; ++i) {
        const std::uint32_t label = row[i];
        if (label == 0)
          continue;
        if (label != last_label) {
          const auto it = row_of_.find(label);
          if (it == row_of_.end())
            continue;  // not seen in the moments pass
          last_label = label;
          last_row = it->second;
        }
        const Vec3& c = table_.centroid[last_row];
        const double dx = origin_[0] + double(i) * spacing_[0] - c[0], dy = y - c[1], dz = z - c[2];
        max_distance_[last_row] = std::max(max_distance_[last_row], dx * dx + dy * dy + dz * dz);
      }
    }
  }
}

const GrainTable& LabelStatistics::table() {
  const double half_voxel = (spacing_[0] + spacing_[1] + spacing_[2]) / 6.0;
  for (std::size_t r = 0; r < table_.size(); ++r) {
    table_.radius[r] = std::sqrt(max_distance_[r]) + half_voxel;
  }
  return table_;
}

GrainTable measure_labels(const Volume& labels, double density, Progress progress) {
  if (labels.type != VoxelType::uint32 || !labels.in_memory()) {
    throw FileError("label volume '" + labels.source_path +
                    "' must be an in-memory uint32 volume, got " + voxel_type_name(labels.type));
  }
  for (double s : labels.spacing) {
    if (!(s > 0) || !std::isfinite(s)) {
      throw FileError("label volume '" + labels.source_path + "' has voxel size " +
                      std::to_string(s) + " m, expected a positive number");
    }
  }
  progress.begin_step("measuring grains");
  const auto data = labels.as<std::uint32_t>();
  const std::int64_t slice = labels.dims[0] * labels.dims[1];
  LabelStatistics stats(labels.dims, labels.spacing, labels.origin, density);
  const std::int64_t nz = labels.dims[2];
  for (std::int64_t z = 0; z < nz; ++z) {
    progress.check_cancelled();
    stats.add_moments(
        data.subspan(static_cast<std::size_t>(z * slice), static_cast<std::size_t>(slice)), z);
    progress.update(0.5 * double(z + 1) / double(nz));
  }
  stats.finish_moments();
  for (std::int64_t z = 0; z < nz; ++z) {
    progress.check_cancelled();
    stats.add_radii(
        data.subspan(static_cast<std::size_t>(z * slice), static_cast<std::size_t>(slice)), z);
    progress.update(0.5 + 0.5 * double(z + 1) / double(nz));
  }
  return stats.table();
}

}  // namespace burrow::segment
