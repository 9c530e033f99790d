#include "burrow/segment/label_statistics.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <unordered_map>

#include "burrow/error.h"

namespace burrow::segment {

namespace {

struct Accumulator {
  std::int64_t count = 0;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();  // Σ x xᵀ
  std::array<std::int64_t, 6> box{INT64_MAX, INT64_MAX, INT64_MAX, INT64_MIN, INT64_MIN, INT64_MIN};
};

Quat quaternion_of(const Eigen::Matrix3d& rotation) {
  const Eigen::Quaterniond q(rotation);
  return {q.w(), q.x(), q.y(), q.z()};
}

}  // namespace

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
  const auto data = labels.as<std::uint32_t>();
  const auto [nx, ny, nz] = labels.dims;
  const Eigen::Vector3d spacing(labels.spacing[0], labels.spacing[1], labels.spacing[2]);
  const Eigen::Vector3d origin(labels.origin[0], labels.origin[1], labels.origin[2]);

  progress.begin_step("measuring grains");
  // Pass 1: counts, first and second moments, bounding boxes.
  std::unordered_map<std::uint32_t, std::size_t> row_of;
  std::vector<Accumulator> acc;
  std::vector<std::uint32_t> ids;
  for (std::int64_t k = 0; k < nz; ++k) {
    progress.check_cancelled();
    progress.update(0.5 * double(k) / double(nz));
    for (std::int64_t j = 0; j < ny; ++j) {
      for (std::int64_t i = 0; i < nx; ++i) {
        const std::uint32_t label = data[static_cast<std::size_t>((k * ny + j) * nx + i)];
        if (label == 0) {
          continue;
        }
        auto [it, inserted] = row_of.try_emplace(label, acc.size());
        if (inserted) {
          acc.emplace_back();
          ids.push_back(label);
        }
        Accumulator& a = acc[it->second];
        const Eigen::Vector3d x =
            origin + Eigen::Vector3d(double(i), double(j), double(k)).cwiseProduct(spacing);
        ++a.count;
        a.sum += x;
        a.second += x * x.transpose();
        const std::array<std::int64_t, 3> ijk{i, j, k};
        for (int d = 0; d < 3; ++d) {
          a.box[d] = std::min(a.box[d], ijk[d]);
          a.box[d + 3] = std::max(a.box[d + 3], ijk[d]);
        }
      }
    }
  }

  // Rows in ascending label order, independent of scan order.
  std::vector<std::size_t> order(ids.size());
  for (std::size_t r = 0; r < order.size(); ++r) {
    order[r] = r;
  }
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return ids[a] < ids[b]; });

  const double voxel_volume = spacing.prod();
  GrainTable t;
  t.resize(ids.size());
  std::vector<Eigen::Vector3d> centroids(ids.size());
  for (std::size_t r = 0; r < order.size(); ++r) {
    const Accumulator& a = acc[order[r]];
    const double n = double(a.count);
    const Eigen::Vector3d c = a.sum / n;
    centroids[order[r]] = c;
    const Eigen::Matrix3d covariance = a.second / n - c * c.transpose();  // m²
    // Inertia of point masses about the centroid, plus each voxel cube's own inertia.
    const double mass = density * voxel_volume * n;
    Eigen::Matrix3d inertia =
        mass * (covariance.trace() * Eigen::Matrix3d::Identity() - covariance);
    const Eigen::Vector3d s2 = spacing.cwiseProduct(spacing);
    inertia += mass / 12.0 *
               Eigen::Vector3d(s2.y() + s2.z(), s2.x() + s2.z(), s2.x() + s2.y())
                   .asDiagonal()
                   .toDenseMatrix();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(inertia);
    Eigen::Matrix3d axes = eigen.eigenvectors();
    if (axes.determinant() < 0) {
      axes.col(2) = -axes.col(2);
    }
    t.id[r] = ids[order[r]];
    t.voxel_count[r] = a.count;
    t.volume[r] = voxel_volume * n;
    t.centroid[r] = {c.x(), c.y(), c.z()};
    t.principal_inertia[r] = {eigen.eigenvalues()[0], eigen.eigenvalues()[1],
                              eigen.eigenvalues()[2]};
    t.orientation[r] = quaternion_of(axes);
    t.equivalent_radius[r] = std::cbrt(3.0 * t.volume[r] / (4.0 * std::numbers::pi));
    t.bounding_box[r] = a.box;
    t.flags[r] =
        (a.box[2] == 0 ? grain_cut_by_bottom : 0u) | (a.box[5] == nz - 1 ? grain_cut_by_top : 0u);
  }

  // Pass 2: largest centroid distance per grain.
  std::vector<double> max_distance(ids.size(), 0.0);
  for (std::int64_t k = 0; k < nz; ++k) {
    progress.check_cancelled();
    progress.update(0.5 + 0.5 * double(k) / double(nz));
    for (std::int64_t j = 0; j < ny; ++j) {
      for (std::int64_t i = 0; i < nx; ++i) {
        const std::uint32_t label = data[static_cast<std::size_t>((k * ny + j) * nx + i)];
        if (label == 0) {
          continue;
        }
        const std::size_t a = row_of[label];
        const Eigen::Vector3d x =
            origin + Eigen::Vector3d(double(i), double(j), double(k)).cwiseProduct(spacing);
        max_distance[a] = std::max(max_distance[a], (x - centroids[a]).norm());
      }
    }
  }
  const double half_voxel = spacing.mean() / 2.0;
  for (std::size_t r = 0; r < order.size(); ++r) {
    t.radius[r] = max_distance[order[r]] + half_voxel;
  }
  progress.update(1.0);
  return t;
}

}  // namespace burrow::segment
