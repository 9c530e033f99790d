#include "burrow/avatar/build_avatars.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <unordered_map>

#include "burrow/avatar/level_set.h"
#include "burrow/error.h"
#include "parallel.h"

namespace burrow::avatar {

namespace {

struct Scratch {
  std::vector<float> crop, blur;
  LevelSetGrid grid;
  std::vector<float> reinit;
  std::vector<Eigen::Vector3d> candidates;
  std::vector<double> min_distance2;
};

struct OneAvatar {
  bool ok = false;
  Index3 dims{0, 0, 0};
  double spacing = 0;
  Vec3 origin{};
  std::vector<float> phi;
  std::vector<std::array<float, 3>> nodes;
  double mass = 0, area = 0;
  Vec3 com{}, inertia{};
  Quat orientation{1, 0, 0, 0};
};

// Separable Gaussian of σ (voxels) along each axis, zero outside the block.
void gaussian_smooth(std::vector<float>& data, const Index3& dims, const Vec3& sigma,
                     std::vector<float>& tmp) {
  const std::int64_t stride[3] = {1, dims[0], dims[0] * dims[1]};
  tmp.resize(data.size());
  for (int axis = 0; axis < 3; ++axis) {
    if (sigma[axis] <= 0)
      continue;
    const int radius = static_cast<int>(std::ceil(3 * sigma[axis]));
    std::vector<float> weight(2 * radius + 1);
    double total = 0;
    for (int t = -radius; t <= radius; ++t)
      total += weight[t + radius] =
          static_cast<float>(std::exp(-0.5 * t * t / (sigma[axis] * sigma[axis])));
    for (float& w : weight)
      w = static_cast<float>(w / total);
    const std::int64_t n = dims[axis];
    for (std::int64_t k = 0; k < dims[2]; ++k)
      for (std::int64_t j = 0; j < dims[1]; ++j)
        for (std::int64_t i = 0; i < dims[0]; ++i) {
          const std::int64_t ijk[3] = {i, j, k};
          const std::int64_t at = i + stride[1] * j + stride[2] * k;
          const std::int64_t c = ijk[axis];
          float sum = 0;
          for (int t = std::max<std::int64_t>(-radius, -c);
               t <= std::min<std::int64_t>(radius, n - 1 - c); ++t)
            sum += weight[t + radius] * data[at + t * stride[axis]];
          tmp[at] = sum;
        }
    data.swap(tmp);
  }
}

double trilinear(const std::vector<float>& v, const Index3& dims, const Eigen::Vector3d& u) {
  double value = 0;
  const std::int64_t i0 = static_cast<std::int64_t>(std::floor(u[0]));
  const std::int64_t j0 = static_cast<std::int64_t>(std::floor(u[1]));
  const std::int64_t k0 = static_cast<std::int64_t>(std::floor(u[2]));
  const double fx = u[0] - double(i0), fy = u[1] - double(j0), fz = u[2] - double(k0);
  for (int dk = 0; dk < 2; ++dk)
    for (int dj = 0; dj < 2; ++dj)
      for (int di = 0; di < 2; ++di) {
        const std::int64_t i = i0 + di, j = j0 + dj, k = k0 + dk;
        if (i < 0 || j < 0 || k < 0 || i >= dims[0] || j >= dims[1] || k >= dims[2])
          continue;
        const double w = (di ? fx : 1 - fx) * (dj ? fy : 1 - fy) * (dk ? fz : 1 - fz);
        value += w * v[static_cast<std::size_t>(i + dims[0] * (j + dims[1] * k))];
      }
  return value;
}

// Evenly spread nodes: farthest-point sampling of surface points, starting from the point
// farthest from the centre of mass (the body frame's origin).
void farthest_points(const std::vector<Eigen::Vector3d>& points, std::size_t count,
                     std::vector<double>& min_distance2, std::vector<std::array<float, 3>>& out) {
  out.clear();
  if (points.empty())
    return;
  std::size_t current = 0;
  for (std::size_t p = 1; p < points.size(); ++p)
    if (points[p].squaredNorm() > points[current].squaredNorm())
      current = p;
  min_distance2.assign(points.size(), std::numeric_limits<double>::infinity());
  const std::size_t n = std::min(count, points.size());
  for (std::size_t taken = 0; taken < n; ++taken) {
    const Eigen::Vector3d chosen = points[current];
    out.push_back({static_cast<float>(chosen[0]), static_cast<float>(chosen[1]),
                   static_cast<float>(chosen[2])});
    std::size_t next = 0;
    double farthest = -1;
    for (std::size_t p = 0; p < points.size(); ++p) {
      const double d2 = std::min(min_distance2[p], (points[p] - chosen).squaredNorm());
      min_distance2[p] = d2;
      if (d2 > farthest) {
        farthest = d2;
        next = p;
      }
    }
    current = next;
  }
}

OneAvatar build_one(const Volume& labels, std::span<const std::uint32_t> voxels,
                    const GrainTable& grains, std::size_t row, const Parameters& parameters,
                    Scratch& s) {
  OneAvatar out;
  const std::uint32_t id = grains.id[row];
  const auto& box = grains.bounding_box[row];
  const AvatarParameters& ap = parameters.avatar;
  const double sigma = ap.smoothing_voxels;
  const std::int64_t pad = static_cast<std::int64_t>(std::ceil(3 * sigma)) + 2;
  const Index3 lo{box[0] - pad, box[1] - pad, box[2] - pad};
  const Index3 crop_dims{box[3] - box[0] + 1 + 2 * pad, box[4] - box[1] + 1 + 2 * pad,
                         box[5] - box[2] + 1 + 2 * pad};
  const std::int64_t nx = labels.dims[0], ny = labels.dims[1], nz = labels.dims[2];

  const Eigen::Matrix3d rotation =
      Eigen::Quaterniond(grains.orientation[row][0], grains.orientation[row][1],
                         grains.orientation[row][2], grains.orientation[row][3])
          .normalized()
          .toRotationMatrix();
  const Eigen::Vector3d centroid(grains.centroid[row][0], grains.centroid[row][1],
                                 grains.centroid[row][2]);
  const Eigen::Vector3d spacing(labels.spacing[0], labels.spacing[1], labels.spacing[2]);
  const Eigen::Vector3d volume_origin(labels.origin[0], labels.origin[1], labels.origin[2]);

  // The grain's voxels as an indicator, and their extent in the principal frame.
  s.crop.assign(static_cast<std::size_t>(crop_dims[0] * crop_dims[1] * crop_dims[2]), 0.0f);
  Eigen::Vector3d body_min = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d body_max = -body_min;
  std::int64_t inside = 0;
  for (std::int64_t k = std::max<std::int64_t>(box[2], 0); k <= std::min(box[5], nz - 1); ++k)
    for (std::int64_t j = std::max<std::int64_t>(box[1], 0); j <= std::min(box[4], ny - 1); ++j)
      for (std::int64_t i = std::max<std::int64_t>(box[0], 0); i <= std::min(box[3], nx - 1); ++i) {
        if (voxels[static_cast<std::size_t>(i + nx * (j + ny * k))] != id)
          continue;
        ++inside;
        s.crop[static_cast<std::size_t>(
            (i - lo[0]) + crop_dims[0] * ((j - lo[1]) + crop_dims[1] * (k - lo[2])))] = 1.0f;
        const Eigen::Vector3d world =
            volume_origin + Eigen::Vector3d(double(i), double(j), double(k)).cwiseProduct(spacing);
        const Eigen::Vector3d body = rotation.transpose() * (world - centroid);
        body_min = body_min.cwiseMin(body);
        body_max = body_max.cwiseMax(body);
      }
  if (inside == 0)
    return out;
  gaussian_smooth(s.crop, crop_dims, {sigma, sigma, sigma}, s.blur);

  // The local grid in the principal frame.
  const double radius =
      grains.equivalent_radius[row] > 0 ? grains.equivalent_radius[row] : 0.5 * spacing.minCoeff();
  // The coarsest grid that keeps `min_cells_per_radius` cells per radius: at the paper's
  // scale (16 voxels per radius) that is 1.6 voxels, and 60,000 grids fit in 4 GB.
  const double h = radius / ap.min_cells_per_radius;
  const double margin = 0.5 * spacing.norm() + 2 * h;
  body_min.array() -= margin;
  body_max.array() += margin;
  LevelSetGrid& grid = s.grid;
  grid.spacing = h;
  for (int d = 0; d < 3; ++d) {
    grid.dims[d] = static_cast<std::int64_t>(std::ceil((body_max[d] - body_min[d]) / h)) + 1;
    grid.origin[d] = body_min[d];
  }
  grid.phi.resize(static_cast<std::size_t>(grid.dims[0] * grid.dims[1] * grid.dims[2]));
  const Eigen::Vector3d crop_origin = Eigen::Vector3d(double(lo[0]), double(lo[1]), double(lo[2]));
  std::size_t at = 0;
  for (std::int64_t k = 0; k < grid.dims[2]; ++k)
    for (std::int64_t j = 0; j < grid.dims[1]; ++j)
      for (std::int64_t i = 0; i < grid.dims[0]; ++i, ++at) {
        const Eigen::Vector3d body =
            body_min + h * Eigen::Vector3d(double(i), double(j), double(k));
        const Eigen::Vector3d world = rotation * body + centroid;
        const Eigen::Vector3d u = (world - volume_origin).cwiseQuotient(spacing) - crop_origin;
        grid.phi[at] = static_cast<float>(0.5 - trilinear(s.crop, crop_dims, u));
      }
  reinitialise(grid, s.reinit);
  if (std::none_of(grid.phi.begin(), grid.phi.end(), [](float v) { return v < 0; }))
    return out;

  const double density = parameters.dem.density;
  const MassProperties mp =
      integrate_mass_properties(grid.ref(), density, ap.heaviside_width_cells * h);
  if (!(mp.mass > 0))
    return out;
  // Body frame: origin at the centre of mass, axes those of the grid.
  for (int d = 0; d < 3; ++d)
    grid.origin[d] -= mp.center_of_mass[d];
  const Eigen::Vector3d com_world =
      centroid +
      rotation * Eigen::Vector3d(mp.center_of_mass[0], mp.center_of_mass[1], mp.center_of_mass[2]);

  // Surface points: grid samples (and sub-samples) near the surface, projected onto it.
  const LevelSetRef ref = grid.ref();
  const double wanted = 3.0 * double(ap.surface_nodes);
  const int sub =
      std::clamp(static_cast<int>(
                     std::ceil(std::cbrt(0.5 * wanted * h * h / std::max(mp.surface_area, 1e-30)))),
                 1, 3);
  s.candidates.clear();
  at = 0;
  for (std::int64_t k = 0; k < grid.dims[2]; ++k)
    for (std::int64_t j = 0; j < grid.dims[1]; ++j)
      for (std::int64_t i = 0; i < grid.dims[0]; ++i, ++at) {
        if (std::abs(grid.phi[at]) >= h)
          continue;
        for (int c = 0; c < sub; ++c)
          for (int b = 0; b < sub; ++b)
            for (int a = 0; a < sub; ++a) {
              Vec3 q{grid.origin[0] + h * (double(i) + double(a) / sub),
                     grid.origin[1] + h * (double(j) + double(b) / sub),
                     grid.origin[2] + h * (double(k) + double(c) / sub)};
              bool good = false;
              for (int iteration = 0; iteration < 3; ++iteration) {
                const LevelSetSample f = sample(ref, q);
                const double g2 = f.gradient[0] * f.gradient[0] + f.gradient[1] * f.gradient[1] +
                                  f.gradient[2] * f.gradient[2];
                if (!f.inside || g2 < 0.25)
                  break;
                if (std::abs(f.phi) < 1e-3 * h) {
                  good = true;
                  break;
                }
                for (int d = 0; d < 3; ++d)
                  q[d] -= f.phi * f.gradient[d] / g2;
              }
              if (good)
                s.candidates.emplace_back(q[0], q[1], q[2]);
            }
      }
  farthest_points(s.candidates, static_cast<std::size_t>(ap.surface_nodes), s.min_distance2,
                  out.nodes);
  if (out.nodes.size() < 4)
    return out;

  out.ok = true;
  out.dims = grid.dims;
  out.spacing = h;
  out.origin = grid.origin;
  out.phi = grid.phi;
  out.mass = mp.mass;
  out.area = mp.surface_area;
  out.com = {com_world[0], com_world[1], com_world[2]};
  out.inertia = {mp.inertia[0], mp.inertia[1], mp.inertia[2]};
  out.orientation = grains.orientation[row];
  return out;
}

}  // namespace

AvatarBuild build_avatars(const Volume& labels, const GrainTable& grains,
                          const Parameters& parameters, Progress progress) {
  if (labels.type != VoxelType::uint32 || !labels.in_memory()) {
    throw FileError("build_avatars: expected an in-memory uint32 label volume, got " +
                    std::string(voxel_type_name(labels.type)));
  }
  if (!(labels.spacing[0] > 0 && labels.spacing[1] > 0 && labels.spacing[2] > 0)) {
    throw ParameterError("build_avatars: the label volume's voxel size must be positive");
  }
  progress.begin_step("building avatars");
  AvatarBuild out;
  const std::span<const std::uint32_t> voxels = labels.as<std::uint32_t>();
  tbb::enumerable_thread_specific<Scratch> scratch;
  constexpr std::size_t chunk = 256;  // bounds the memory of built-but-unappended avatars
  std::vector<OneAvatar> built;
  for (std::size_t begin = 0; begin < grains.size(); begin += chunk) {
    progress.check_cancelled();
    const std::size_t end = std::min(grains.size(), begin + chunk);
    built.assign(end - begin, OneAvatar{});
    parallel::for_each(tbb::blocked_range<std::size_t>(begin, end),
                       [&](const tbb::blocked_range<std::size_t>& range) {
                         Scratch& s = scratch.local();
                         for (std::size_t row = range.begin(); row != range.end(); ++row)
                           built[row - begin] =
                               build_one(labels, voxels, grains, row, parameters, s);
                       });
    for (std::size_t row = begin; row < end; ++row) {
      OneAvatar& a = built[row - begin];
      if (!a.ok) {
        out.failed.push_back(grains.id[row]);
        continue;
      }
      out.avatars.append(grains.id[row], a.dims, a.spacing, a.origin, a.phi, a.nodes, a.mass, a.com,
                         a.inertia, a.orientation);
      out.surface_area.push_back(a.area);
    }
    progress.update(double(end) / double(grains.size()));
  }
  return out;
}

void apply_avatar_measurements(GrainTable& grains, const AvatarBuild& build, double density) {
  std::unordered_map<std::uint32_t, std::size_t> avatar_of;
  for (std::size_t a = 0; a < build.avatars.size(); ++a)
    avatar_of.emplace(build.avatars.grain_id[a], a);
  grains.surface_area.assign(grains.size(), 0);
  grains.sphericity.assign(grains.size(), 0);
  for (std::size_t r = 0; r < grains.size(); ++r) {
    const auto it = avatar_of.find(grains.id[r]);
    if (it == avatar_of.end()) {
      grains.flags[r] |= grain_non_physical;
      continue;
    }
    const double area = build.surface_area[it->second];
    const double volume = build.avatars.mass[it->second] / density;
    grains.surface_area[r] = area;
    grains.sphericity[r] =
        area > 0 ? std::cbrt(std::numbers::pi) * std::pow(6 * volume, 2.0 / 3.0) / area : 0;
  }
}

}  // namespace burrow::avatar
