#include "burrow/model/avatar.h"

#include <cassert>
#include <cmath>

namespace burrow {

AvatarView AvatarSet::view(std::size_t a) const {
  assert(a < size());
  const auto phi_begin = static_cast<std::size_t>(phi_offset[a]);
  const auto phi_end = static_cast<std::size_t>(phi_offset[a + 1]);
  const auto node_begin = static_cast<std::size_t>(node_offset[a]);
  const auto node_end = static_cast<std::size_t>(node_offset[a + 1]);
  return AvatarView{
      grain_id[a],
      grid_dims[a],
      grid_spacing[a],
      grid_origin[a],
      std::span<const float>(phi).subspan(phi_begin, phi_end - phi_begin),
      std::span<const std::array<float, 3>>(nodes).subspan(node_begin, node_end - node_begin),
      mass[a],
      center_of_mass[a],
      principal_inertia[a],
      orientation[a],
      bounding_radius[a]};
}

void AvatarSet::append(std::uint32_t id, Index3 dims, double spacing, Vec3 origin,
                       std::span<const float> phi_values,
                       std::span<const std::array<float, 3>> node_values, double grain_mass,
                       Vec3 com, Vec3 inertia, Quat rotation) {
  assert(static_cast<std::int64_t>(phi_values.size()) == dims[0] * dims[1] * dims[2]);
  grain_id.push_back(id);
  grid_dims.push_back(dims);
  grid_spacing.push_back(spacing);
  grid_origin.push_back(origin);
  phi.insert(phi.end(), phi_values.begin(), phi_values.end());
  phi_offset.push_back(phi.size());
  nodes.insert(nodes.end(), node_values.begin(), node_values.end());
  node_offset.push_back(nodes.size());
  mass.push_back(grain_mass);
  center_of_mass.push_back(com);
  principal_inertia.push_back(inertia);
  orientation.push_back(rotation);
  double r_max = 0;
  for (const auto& n : node_values) {
    r_max =
        std::max(r_max, std::sqrt(double(n[0]) * n[0] + double(n[1]) * n[1] + double(n[2]) * n[2]));
  }
  bounding_radius.push_back(r_max);
}

bool AvatarSet::consistent() const {
  const std::size_t n = grain_id.size();
  if (grid_dims.size() != n || grid_spacing.size() != n || grid_origin.size() != n ||
      phi_offset.size() != n + 1 || node_offset.size() != n + 1 || mass.size() != n ||
      center_of_mass.size() != n || principal_inertia.size() != n || orientation.size() != n ||
      bounding_radius.size() != n) {
    return false;
  }
  if (phi_offset.front() != 0 || node_offset.front() != 0 || phi_offset.back() != phi.size() ||
      node_offset.back() != nodes.size()) {
    return false;
  }
  for (std::size_t a = 0; a < n; ++a) {
    const auto& d = grid_dims[a];
    // A grain's grid is a few hundred cells a side; the bound keeps the product exact.
    constexpr std::int64_t largest_side = std::int64_t{1} << 20;
    if (d[0] < 0 || d[1] < 0 || d[2] < 0 || d[0] > largest_side || d[1] > largest_side ||
        d[2] > largest_side || phi_offset[a + 1] < phi_offset[a] ||
        node_offset[a + 1] < node_offset[a] ||
        phi_offset[a + 1] - phi_offset[a] != static_cast<std::uint64_t>(d[0] * d[1] * d[2])) {
      return false;
    }
  }
  return true;
}

}  // namespace burrow
