#include "burrow/avatar/slice_labels.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <unordered_map>

#include "burrow/avatar/level_set.h"
#include "burrow/error.h"

namespace burrow::avatar {

SliceGeometry slice_geometry(const Volume& volume, int axis, std::int64_t index) {
  if (axis < 0 || axis > 2) {
    throw ParameterError("slice axis " + std::to_string(axis) +
                         "; expected 0 (x, sagittal), 1 (y, coronal) or 2 (z, axial)");
  }
  const auto a = static_cast<std::size_t>(axis);
  if (index < 0 || index >= volume.dims[a]) {
    throw ParameterError("slice " + std::to_string(index) + " across axis " + std::to_string(axis) +
                         "; expected 0.." + std::to_string(volume.dims[a] - 1));
  }
  const std::size_t u = axis == 0 ? 1 : 0, v = axis == 2 ? 1 : 2;
  return {axis, index, volume.dims[u], volume.dims[v]};
}

std::vector<std::uint32_t> label_slice(const AvatarSet& avatars, const GrainTable& grains,
                                       const Volume& volume, int axis, std::int64_t index,
                                       const RigidTransform& to_reference,
                                       std::span<const std::uint8_t> present) {
  const SliceGeometry s = slice_geometry(volume, axis, index);
  const auto a = static_cast<std::size_t>(axis);
  const std::size_t ua = axis == 0 ? 1 : 0, va = axis == 2 ? 1 : 2;
  std::vector<std::uint32_t> labels(static_cast<std::size_t>(s.width * s.height), 0);
  std::vector<float> best(labels.size(), 0.0F);
  // Grain centres are taken into the scan's frame by the inverse transform (rigid, so
  // distances and radii carry over): x_scan = Rᵀ x_ref − Rᵀ t.
  const Vec3 minus_t = rotate_inverse(to_reference.rotation, to_reference.translation);
  const double plane = volume.origin[a] + static_cast<double>(index) * volume.spacing[a];

  std::unordered_map<std::uint32_t, std::size_t> avatar_of_id;
  for (std::size_t k = 0; k < avatars.size(); ++k) {
    avatar_of_id.emplace(avatars.grain_id[k], k);
  }
  for (std::size_t row = 0; row < grains.size(); ++row) {
    if (!present.empty() && (row >= present.size() || present[row] == 0)) {
      continue;
    }
    const auto found = avatar_of_id.find(grains.id[row]);
    const bool has_avatar = found != avatar_of_id.end();
    const AvatarView view = has_avatar ? avatars.view(found->second) : AvatarView{};
    const Vec3 centre_ref = has_avatar ? view.center_of_mass : grains.centroid[row];
    const double reach =
        has_avatar ? view.bounding_radius + 2 * view.grid_spacing : grains.equivalent_radius[row];
    const Vec3 r = rotate_inverse(to_reference.rotation, centre_ref);
    const Vec3 centre{r[0] - minus_t[0], r[1] - minus_t[1], r[2] - minus_t[2]};
    const double depth = centre[a] - plane;
    if (std::abs(depth) >= reach) {
      continue;
    }
    const double disc = std::sqrt(reach * reach - depth * depth);
    const auto pixel_range = [&](std::size_t axis_k, std::int64_t count) {
      const double lo = (centre[axis_k] - disc - volume.origin[axis_k]) / volume.spacing[axis_k];
      const double hi = (centre[axis_k] + disc - volume.origin[axis_k]) / volume.spacing[axis_k];
      return std::pair{
          std::max<std::int64_t>(0, static_cast<std::int64_t>(std::ceil(lo))),
          std::min<std::int64_t>(count - 1, static_cast<std::int64_t>(std::floor(hi)))};
    };
    const auto [u0, u1] = pixel_range(ua, s.width);
    const auto [v0, v1] = pixel_range(va, s.height);
    const LevelSetRef grid = has_avatar ? LevelSetRef::of(view) : LevelSetRef{};
    for (std::int64_t v = v0; v <= v1; ++v) {
      for (std::int64_t u = u0; u <= u1; ++u) {
        Vec3 x{};
        x[a] = plane;
        x[ua] = volume.origin[ua] + static_cast<double>(u) * volume.spacing[ua];
        x[va] = volume.origin[va] + static_cast<double>(v) * volume.spacing[va];
        const Vec3 world = transform_point(to_reference, x);
        double phi = 0;
        if (has_avatar) {
          const Vec3 d{world[0] - view.center_of_mass[0], world[1] - view.center_of_mass[1],
                       world[2] - view.center_of_mass[2]};
          const LevelSetSample at = sample(grid, rotate_inverse(view.orientation, d));
          if (!at.inside) {
            continue;
          }
          phi = at.phi;
        } else {
          const Vec3& c = grains.centroid[row];
          phi = std::hypot(world[0] - c[0], world[1] - c[1], world[2] - c[2]) -
                grains.equivalent_radius[row];
        }
        const auto p = static_cast<std::size_t>(u + s.width * v);
        if (phi < 0 && (labels[p] == 0 || phi < best[p])) {
          labels[p] = static_cast<std::uint32_t>(row + 1);
          best[p] = static_cast<float>(phi);
        }
      }
    }
  }
  return labels;
}

}  // namespace burrow::avatar
