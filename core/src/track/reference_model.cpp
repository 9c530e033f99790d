#include "burrow/track/reference_model.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "burrow/error.h"
#include "parallel.h"
#include "track/grain_shapes.h"

namespace burrow::track {

namespace {

struct Box {
  Index3 lo{}, hi{};  // inclusive lattice indices, clipped
  [[nodiscard]] bool empty() const { return lo[0] > hi[0] || lo[1] > hi[1] || lo[2] > hi[2]; }
};

Box lattice_box(const Lattice& l, const Eigen::Vector3d& c, double radius) {
  Box b;
  for (int a = 0; a < 3; ++a) {
    b.lo[a] = std::max<std::int64_t>(
        0, static_cast<std::int64_t>(std::floor((c[a] - radius - l.origin[a]) / l.spacing)));
    b.hi[a] = std::min<std::int64_t>(
        l.dims[a] - 1,
        static_cast<std::int64_t>(std::ceil((c[a] + radius - l.origin[a]) / l.spacing)));
  }
  return b;
}

bool inside_container(const Container& c, const std::array<float, 3>& p, double margin) {
  const double z = p[2] - c.axis_center[2];
  if (z < margin || z > c.height - margin)
    return false;
  const double r = c.bottom_radius + (c.top_radius - c.bottom_radius) * z / c.height;
  const double dx = p[0] - c.axis_center[0], dy = p[1] - c.axis_center[1];
  return std::sqrt(dx * dx + dy * dy) < r - margin;
}

}  // namespace

ReferenceModel build_reference_model(const GrainTable& grains, const AvatarSet& avatars,
                                     const ReferenceOptions& options, Progress progress) {
  if (!(options.spacing > 0) || !std::isfinite(options.spacing))
    throw ParameterError("reference model: lattice spacing " + std::to_string(options.spacing) +
                         " m; expected a positive voxel size");
  if (!(options.core_erosion >= 0) || !std::isfinite(options.core_erosion))
    throw ParameterError("reference model: core erosion " + std::to_string(options.core_erosion) +
                         " m; expected ≥ 0");
  if (grains.size() == 0)
    throw ParameterError("reference model: the project has no grains");
  progress.begin_step("rendering the grains onto the frames' lattice");

  ReferenceModel model;
  const std::vector<GrainShape> shapes =
      make_grain_shapes(grains, avatars, &model.grains_as_spheres);
  std::vector<double> radii(grains.equivalent_radius.begin(), grains.equivalent_radius.end());
  std::nth_element(radii.begin(), radii.begin() + std::ptrdiff_t(radii.size() / 2), radii.end());
  const double median_radius = radii[radii.size() / 2];
  const double near = options.near_distance > 0 ? options.near_distance : median_radius;
  model.near_distance = near;

  // The lattice covers every grain's bounding sphere plus the near distance.
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::max());
  Eigen::Vector3d hi = -lo;
  for (const GrainShape& s : shapes) {
    lo = lo.cwiseMin(s.center - Eigen::Vector3d::Constant(s.bounding_radius));
    hi = hi.cwiseMax(s.center + Eigen::Vector3d::Constant(s.bounding_radius));
  }
  const double h = options.spacing;
  Lattice& lattice = model.lattice;
  lattice.spacing = h;
  for (int a = 0; a < 3; ++a) {
    // Aligned to multiples of h so that lattices of one project share their points.
    const double first = std::floor((lo[a] - near - h) / h) * h;
    lattice.origin[a] = first;
    lattice.dims[a] = static_cast<std::int64_t>(std::ceil((hi[a] + near + h - first) / h)) + 1;
  }
  for (int a = 0; a < 3; ++a)
    if (lattice.dims[a] > 65535)
      throw ParameterError("reference model: " + std::to_string(lattice.dims[a]) +
                           " frame voxels across the sample; expected at most 65,535");
  const std::int64_t plane = lattice.dims[0] * lattice.dims[1];
  model.nearest_phi.assign(static_cast<std::size_t>(lattice.count()), static_cast<float>(near));

  // Grains are rendered slab by slab in two colours: a grain starting in slab s writes
  // only slabs s and s + 1, so slabs of one colour never share a lattice point and the
  // minimum over grains is the same whatever the threads do.
  std::vector<Box> boxes(shapes.size());
  std::int64_t thickness = 1;
  for (std::size_t r = 0; r < shapes.size(); ++r) {
    boxes[r] = lattice_box(lattice, shapes[r].center, shapes[r].bounding_radius + near);
    thickness = std::max(thickness, boxes[r].hi[2] - boxes[r].lo[2] + 1);
  }
  const std::int64_t slabs = (lattice.dims[2] + thickness - 1) / thickness;
  std::vector<std::vector<std::size_t>> in_slab(static_cast<std::size_t>(slabs));
  for (std::size_t r = 0; r < shapes.size(); ++r)
    if (!boxes[r].empty())
      in_slab[static_cast<std::size_t>(boxes[r].lo[2] / thickness)].push_back(r);
  for (int colour = 0; colour < 2; ++colour) {
    progress.check_cancelled();
    parallel::for_each(std::int64_t{0}, (slabs + 1 - colour) / 2, [&](std::int64_t half) {
      const std::int64_t slab = 2 * half + colour;
      if (slab >= slabs)
        return;
      for (const std::size_t r : in_slab[static_cast<std::size_t>(slab)]) {
        const Box& b = boxes[r];
        for (std::int64_t k = b.lo[2]; k <= b.hi[2]; ++k)
          for (std::int64_t j = b.lo[1]; j <= b.hi[1]; ++j)
            for (std::int64_t i = b.lo[0]; i <= b.hi[0]; ++i) {
              const auto x = lattice.point(i, j, k);
              const double phi = shapes[r].phi({x[0], x[1], x[2]});
              float& cell =
                  model.nearest_phi[static_cast<std::size_t>(k * plane + j * lattice.dims[0] + i)];
              cell = std::min(cell, static_cast<float>(phi));
            }
      }
    });
    progress.update(0.3 * (colour + 1));
  }

  // Cores: the lattice points at least core_erosion inside the grain. A grain too small
  // for that keeps the points half as deep, then any inside point, then its centre.
  progress.begin_step("collecting grain cores");
  using Packed = ReferenceModel::PackedPoint;
  std::vector<std::vector<Packed>> cores(shapes.size());
  std::vector<std::uint8_t> thin(shapes.size(), 0);
  const auto pack = [](std::int64_t i, std::int64_t j, std::int64_t k) {
    return Packed{static_cast<std::uint16_t>(i), static_cast<std::uint16_t>(j),
                  static_cast<std::uint16_t>(k)};
  };
  parallel::for_each(
      tbb::blocked_range<std::size_t>(0, shapes.size(), 64),
      [&](const tbb::blocked_range<std::size_t>& range) {
        std::vector<std::pair<float, Packed>> candidates;
        for (std::size_t r = range.begin(); r != range.end(); ++r) {
          const GrainShape& s = shapes[r];
          const Box b = lattice_box(lattice, s.center, s.bounding_radius + h);
          candidates.clear();
          for (std::int64_t k = b.lo[2]; k <= b.hi[2]; ++k)
            for (std::int64_t j = b.lo[1]; j <= b.hi[1]; ++j)
              for (std::int64_t i = b.lo[0]; i <= b.hi[0]; ++i) {
                const auto x = lattice.point(i, j, k);
                const double phi = s.phi({x[0], x[1], x[2]});
                if (phi < 0)
                  candidates.push_back({static_cast<float>(phi), pack(i, j, k)});
              }
          for (const double depth : {options.core_erosion, 0.5 * options.core_erosion, 0.0}) {
            for (const auto& [phi, x] : candidates)
              if (phi < -depth)
                cores[r].push_back(x);
            if (cores[r].size() >= 8)
              break;
            cores[r].clear();
            thin[r] = 1;
          }
          if (cores[r].empty()) {
            // The lattice point nearest the centre (inside the lattice by construction).
            Index3 c{};
            for (int a = 0; a < 3; ++a)
              c[a] = std::clamp<std::int64_t>(std::llround((s.center[a] - lattice.origin[a]) / h),
                                              0, lattice.dims[a] - 1);
            cores[r].push_back(pack(c[0], c[1], c[2]));
          }
        }
      });
  std::size_t total = 0;
  for (const auto& c : cores)
    total += c.size();
  model.core_points.reserve(total);
  for (std::size_t r = 0; r < shapes.size(); ++r) {
    model.core_points.insert(model.core_points.end(), cores[r].begin(), cores[r].end());
    model.core_offset.push_back(model.core_points.size());
    model.grains_with_thin_core += thin[r];
    std::vector<Packed>().swap(cores[r]);
  }
  progress.update(0.8);

  // Pore points, thinned with an even stride to at most max_pore_points.
  std::size_t pore_count = 0;
  const auto is_pore = [&](std::size_t p, const std::array<float, 3>& x) {
    const float phi = model.nearest_phi[p];
    return phi > 1.5 * h && phi < near &&
           (!options.container.defined() || inside_container(options.container, x, h));
  };
  for (std::int64_t k = 0; k < lattice.dims[2]; ++k)
    for (std::int64_t j = 0; j < lattice.dims[1]; ++j)
      for (std::int64_t i = 0; i < lattice.dims[0]; ++i) {
        const auto p = static_cast<std::size_t>(k * plane + j * lattice.dims[0] + i);
        pore_count += is_pore(p, lattice.point(i, j, k)) ? 1 : 0;
      }
  const std::size_t stride =
      std::max<std::size_t>(1, (pore_count + options.max_pore_points - 1) /
                                   std::max<std::size_t>(1, options.max_pore_points));
  std::size_t seen = 0;
  for (std::int64_t k = 0; k < lattice.dims[2]; ++k)
    for (std::int64_t j = 0; j < lattice.dims[1]; ++j)
      for (std::int64_t i = 0; i < lattice.dims[0]; ++i) {
        const auto p = static_cast<std::size_t>(k * plane + j * lattice.dims[0] + i);
        const auto x = lattice.point(i, j, k);
        if (is_pore(p, x) && seen++ % stride == 0)
          model.pore_points.push_back(x);
      }
  progress.update(1.0);
  return model;
}

}  // namespace burrow::track
