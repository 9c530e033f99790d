#include "burrow/avatar/contraction.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <unordered_map>

#include "burrow/avatar/level_set.h"

namespace burrow::avatar {

namespace {

struct Deepest {
  double depth = 0;
  double lever = 0;  ///< distance of the deepest node from a's centre of mass (m)
};

Deepest deepest_node(const AvatarView& a, const AvatarView& b) {
  const Eigen::Quaterniond qa(a.orientation[0], a.orientation[1], a.orientation[2],
                              a.orientation[3]);
  const Eigen::Quaterniond qb(b.orientation[0], b.orientation[1], b.orientation[2],
                              b.orientation[3]);
  // Node in a's frame → world → b's frame: p_b = R_bᵀ (R_a n + c_a − c_b).
  const Eigen::Matrix3d to_b = (qb.conjugate() * qa).normalized().toRotationMatrix();
  const Eigen::Vector3d offset =
      qb.conjugate() *
      (Eigen::Vector3d(a.center_of_mass[0], a.center_of_mass[1], a.center_of_mass[2]) -
       Eigen::Vector3d(b.center_of_mass[0], b.center_of_mass[1], b.center_of_mass[2]));
  const LevelSetRef grid = LevelSetRef::of(b);
  Deepest out;
  for (const auto& n : a.nodes) {
    const Eigen::Vector3d local(n[0], n[1], n[2]);
    const Eigen::Vector3d p = to_b * local + offset;
    if (p.squaredNorm() > b.bounding_radius * b.bounding_radius * 1.21)
      continue;  // outside b's bounding sphere (with margin): cannot be inside b
    const LevelSetSample s = sample(grid, {p[0], p[1], p[2]});
    if (s.inside && -s.phi > out.depth) {
      out.depth = -s.phi;
      out.lever = local.norm();
    }
  }
  return out;
}

}  // namespace

double penetration(const AvatarView& a, const AvatarView& b) {
  return deepest_node(a, b).depth;
}

void scale_avatar(AvatarSet& avatars, std::size_t index, double factor) {
  assert(factor > 0 && factor <= 1);
  avatars.grid_spacing[index] *= factor;
  for (double& o : avatars.grid_origin[index])
    o *= factor;
  const auto f = static_cast<float>(factor);
  for (std::uint64_t i = avatars.phi_offset[index]; i < avatars.phi_offset[index + 1]; ++i)
    avatars.phi[i] *= f;
  for (std::uint64_t i = avatars.node_offset[index]; i < avatars.node_offset[index + 1]; ++i)
    for (float& c : avatars.nodes[i])
      c *= f;
  avatars.mass[index] *= factor * factor * factor;
  for (double& m : avatars.principal_inertia[index])
    m *= factor * factor * factor * factor * factor;
  avatars.bounding_radius[index] *= factor;
}

ContractionResult contract_overlapping(AvatarSet& avatars, const ContactList& contacts,
                                       double max_overlap_fraction) {
  ContractionResult out;
  std::unordered_map<std::uint32_t, std::size_t> index_of;
  for (std::size_t a = 0; a < avatars.size(); ++a)
    index_of.emplace(avatars.grain_id[a], a);
  std::vector<char> contracted(avatars.size(), 0);
  for (const auto& [ga, gb] : contacts.pairs) {
    const auto ia = index_of.find(ga), ib = index_of.find(gb);
    if (ia == index_of.end() || ib == index_of.end())
      continue;
    const std::size_t a = ia->second, b = ib->second;
    ++out.pairs_checked;
    for (int round = 0; round < 4; ++round) {
      const AvatarView va = avatars.view(a), vb = avatars.view(b);
      const Deepest ab = deepest_node(va, vb), ba = deepest_node(vb, va);
      const double depth = std::max(ab.depth, ba.depth);
      if (round == 0)
        out.worst_overlap_before = std::max(out.worst_overlap_before, depth);
      const double allowed =
          max_overlap_fraction * std::min(va.bounding_radius, vb.bounding_radius);
      if (depth <= allowed) {
        out.worst_overlap_after = std::max(out.worst_overlap_after, depth);
        break;
      }
      // Each grain withdraws half the excess at the deepest point, whose distance from
      // its centre is the lever (the bounding radius when unknown).
      const double excess = 0.5 * (depth - allowed);
      const double lever_a = ab.depth >= ba.depth ? ab.lever : va.bounding_radius;
      const double lever_b = ba.depth > ab.depth ? ba.lever : vb.bounding_radius;
      scale_avatar(avatars, a, std::max(0.5, 1 - excess / std::max(lever_a, 1e-12)));
      scale_avatar(avatars, b, std::max(0.5, 1 - excess / std::max(lever_b, 1e-12)));
      contracted[a] = contracted[b] = 1;
      if (round == 3) {
        const AvatarView fa = avatars.view(a), fb = avatars.view(b);
        out.worst_overlap_after =
            std::max(out.worst_overlap_after, std::max(penetration(fa, fb), penetration(fb, fa)));
      }
    }
  }
  for (std::size_t a = 0; a < avatars.size(); ++a)
    if (contracted[a])
      out.contracted.push_back(avatars.grain_id[a]);
  std::sort(out.contracted.begin(), out.contracted.end());
  return out;
}

}  // namespace burrow::avatar
