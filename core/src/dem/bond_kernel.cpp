// Moisture cohesion: parallel bonds (Potyondy & Cundall 2004) created automatically
// between close grains, updated incrementally and broken by the peak-stress criterion.

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "engine.h"
#include "nodes_in_sphere.h"
#include "parallel.h"
#include "trilinear_cell.h"

namespace burrow::dem {

using namespace detail;

namespace {

/// Where `p` (shape frame) samples the shape's level set: the cell and the position in it,
/// clamped to the grid, and how far outside the grid p lies.
struct SurfacePoint {
  std::int64_t idx[3];
  double frac[3];
  double distance;  ///< from the surface, positive outside (surface_point)
};

/// Distance of `p` from the shape's surface, positive outside: φ where p is on the grid,
/// else φ at the nearest grid point plus the distance to it (an upper bound that is close
/// for the few cells beyond the grid that bonding looks at).
SurfacePoint surface_point(const ShapeRef& s, const Vec3& p) {
  const std::int64_t n[3] = {s.nx, s.ny, s.nz};
  double outside2 = 0;
  SurfacePoint out;
  for (int d = 0; d < 3; ++d) {
    const double hi = static_cast<double>(n[d] - 1);
    const double raw = (p[d] - s.origin[d]) * s.inv_spacing;
    const double c = std::clamp(raw, 0.0, hi);
    outside2 += (raw - c) * (raw - c);
    out.idx[d] = std::min<std::int64_t>(static_cast<std::int64_t>(c), n[d] - 2);
    out.frac[d] = c - static_cast<double>(out.idx[d]);
  }
  const TrilinearCell cell(s, out.idx[0], out.idx[1], out.idx[2], out.frac[0], out.frac[1],
                           out.frac[2]);
  out.distance = cell.value() + std::sqrt(outside2) * s.spacing;
  return out;
}

struct BondGeometry {
  double radius, I, J;
};

BondGeometry bond_geometry(const BondLaw& law) {
  const double r = std::sqrt(law.area / std::numbers::pi);
  return {r, std::numbers::pi * r * r * r * r / 4, std::numbers::pi * r * r * r * r / 2};
}

}  // namespace

void Simulation::Impl::create_bonds() {
  const BondLaw& law = model.bonds;
  // Per candidate pair: 1 = it has (or had) a bond — a broken bond leaves friction only,
  // never another bond; 2 = a bond made in this pass. Both buffers persist between passes.
  constexpr std::uint8_t has_bond = 1, new_bond = 2;
  std::vector<std::uint8_t>& mark = bond_pass_marks;
  std::vector<Bond>& made = bond_pass_made;
  mark.assign(pairs.size(), 0);
  made.resize(pairs.size());
  {
    std::size_t k = 0;
    for (std::size_t p = 0; p < pairs.size(); ++p) {
      const auto key = (std::uint64_t{pairs[p].a} << 32) | pairs[p].b;
      while (k < bonds.size() && ((std::uint64_t{bonds[k].a} << 32) | bonds[k].b) < key)
        ++k;
      if (k < bonds.size() && bonds[k].a == pairs[p].a && bonds[k].b == pairs[p].b)
        mark[p] = has_bond;
    }
  }
  parallel::for_each(tbb::blocked_range<std::size_t>(0, pairs.size(), 16), [&](const auto& range) {
    for (std::size_t p = range.begin(); p < range.end(); ++p) {
      const Pair& pair = pairs[p];
      // Two sleeping grains have not moved since a pass looked at them (to within the
      // sleep speed over the few steps before they slept).
      if (mark[p] == has_bond || resting(pair.a, pair.b))
        continue;
      const bool master_is_a = model.bounding_radius[pair.a] <= model.bounding_radius[pair.b];
      const std::uint32_t m = master_is_a ? pair.a : pair.b, s = master_is_a ? pair.b : pair.a;
      const double reach = model.bounding_radius[s] + law.gap;
      const Vec3& xm = state.position[m];
      const Vec3& xs = state.position[s];
      if (norm(xm - xs) > model.bounding_radius[m] + reach)
        continue;
      const ShapeRef& master = shapes[model.shape[m]];
      const ShapeRef& slave = shapes[model.shape[s]];
      const Mat3 M = transposed_times(rotation[s], rotation[m]);
      const Vec3 t = mul_transposed(rotation[s], xm - xs);
      double best = law.gap;
      std::uint32_t best_node = UINT32_MAX;
      SurfacePoint best_point{};
      Vec3 best_q{};
      std::vector<std::uint32_t>& near = near_nodes.local();
      const std::uint32_t near_count =
          nodes_in_sphere(master, M, t, static_cast<float>(reach * reach * (1 + 1e-4)), near);
      // The lanes the pre-filter read, not the avatar's own node array: one copy in the cache.
      const float* xs_lane = master.node_lanes;
      const float* ys_lane = xs_lane + master.lane_count;
      const float* zs_lane = ys_lane + master.lane_count;
      for (std::uint32_t j = 0; j < near_count; ++j) {
        const std::uint32_t k = near[j];
        const Vec3 q = mul(M, Vec3{xs_lane[k], ys_lane[k], zs_lane[k]}) + t;
        if (norm2(q) > reach * reach)
          continue;
        const SurfacePoint point = surface_point(slave, q);
        if (point.distance < best) {
          best = point.distance;
          best_node = k;
          best_point = point;
          best_q = q;
        }
      }
      if (best_node == UINT32_MAX)
        continue;
      // The gradient only at the closest node: its 48 loads are most of a node's cost.
      const Vec3 best_gradient =
          continuous_gradient(slave, best_point.idx[0], best_point.idx[1], best_point.idx[2],
                              best_point.frac[0], best_point.frac[1], best_point.frac[2]);
      const double g = norm(best_gradient);
      if (!(g > 0))
        continue;
      // The two closest points: the master's node, and its projection on the slave.
      const Vec3 n_slave = (1 / g) * best_gradient;  // out of the slave, slave frame
      const Vec3 on_slave = best_q - std::max(best, 0.0) * n_slave;
      const auto& nk = master.nodes[best_node];
      const Vec3 on_master{nk[0], nk[1], nk[2]};
      const Vec3 n_world = mul(rotation[s], n_slave);
      const Vec3 n_ab = master_is_a ? -n_world : n_world;  // from a towards b
      Bond bond;
      bond.a = pair.a;
      bond.b = pair.b;
      const Vec3 on_a = master_is_a ? on_master : on_slave;
      const Vec3 on_b = master_is_a ? on_slave : on_master;
      bond.attach_a = on_a;
      bond.attach_b = on_b;
      bond.normal_a = mul_transposed(rotation[pair.a], n_ab);
      bond.normal_b = mul_transposed(rotation[pair.b], n_ab);
      bond.normal = n_ab;
      made[p] = bond;
      mark[p] = new_bond;
    }
  });
  if (std::find(mark.begin(), mark.end(), new_bond) == mark.end())
    return;
  std::vector<Bond> merged;
  merged.reserve(bonds.size() + pairs.size());
  std::size_t k = 0;
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    if (mark[p] != new_bond)
      continue;
    const auto key = (std::uint64_t{made[p].a} << 32) | made[p].b;
    while (k < bonds.size() && ((std::uint64_t{bonds[k].a} << 32) | bonds[k].b) < key)
      merged.push_back(bonds[k++]);
    merged.push_back(made[p]);
  }
  while (k < bonds.size())
    merged.push_back(bonds[k++]);
  bonds = std::move(merged);
  rebuild_bond_lists();
}

void Simulation::Impl::update_bonds() {
  const BondLaw& law = model.bonds;
  const BondGeometry geo = bond_geometry(law);
  const double dt = step_size();
  const double kn = law.normal_stiffness, ks = law.shear_stiffness;
  const double bend_stiffness = kn / law.area * geo.I, twist_stiffness = ks / law.area * geo.J;
  const double sigma_c = law.normal_strength / law.area, tau_c = law.shear_strength / law.area;
  parallel::for_each(tbb::blocked_range<std::size_t>(0, bonds.size(), 64), [&](const auto& range) {
    for (std::size_t i = range.begin(); i < range.end(); ++i) {
      Bond& bond = bonds[i];
      BondResult& out = bond_results[i];
      out = BondResult{};
      if (!bond.intact)
        continue;
      const std::uint32_t a = bond.a, b = bond.b;
      Vec3 n = mul(rotation[a], bond.normal_a) + mul(rotation[b], bond.normal_b);
      n = (1 / norm(n)) * n;
      const Vec3 ca = mul(rotation[a], bond.attach_a) + state.position[a];
      const Vec3 cb = mul(rotation[b], bond.attach_b) + state.position[b];
      const Vec3 c = 0.5 * (ca + cb);
      const Vec3 arm_a = c - state.position[a], arm_b = c - state.position[b];
      const Vec3 v = (state.velocity[b] + cross(omega_world[b], arm_b)) -
                     (state.velocity[a] + cross(omega_world[a], arm_a));
      const Vec3 du = dt * v;
      const double dun = dot(du, n);
      const Vec3 dus = du - dun * n;
      const Vec3 dtheta = dt * (omega_world[b] - omega_world[a]);
      const double dtn = dot(dtheta, n);
      const Vec3 dts = dtheta - dtn * n;
      bond.shear_force = rotate_between(bond.shear_force, bond.normal, n);
      bond.bending = rotate_between(bond.bending, bond.normal, n);
      bond.normal = n;
      bond.normal_force -= kn * dun;
      bond.shear_force -= ks * dus;
      bond.twist -= twist_stiffness * dtn;
      bond.bending -= bend_stiffness * dts;
      bond.shear_force -= dot(bond.shear_force, n) * n;
      bond.bending -= dot(bond.bending, n) * n;
      const double tension = -bond.normal_force;
      const double sigma = tension / law.area + norm(bond.bending) * geo.radius / geo.I;
      const double tau =
          norm(bond.shear_force) / law.area + std::abs(bond.twist) * geo.radius / geo.J;
      if (sigma >= sigma_c || tau >= tau_c) {
        bond.intact = false;
        bond.normal_force = bond.twist = 0;
        bond.shear_force = bond.bending = Vec3{0, 0, 0};
        continue;
      }
      const Vec3 f = bond.normal_force * n + bond.shear_force;
      const Vec3 moment = bond.twist * n + bond.bending;
      out.force_on_b = f;
      out.torque_on_b = moment + cross(arm_b, f);
      out.torque_on_a = -moment - cross(arm_a, f);
      out.elastic =
          0.5 * (bond.normal_force * bond.normal_force / kn + norm2(bond.shear_force) / ks +
                 bond.twist * bond.twist / twist_stiffness + norm2(bond.bending) / bend_stiffness);
    }
  });
}

}  // namespace burrow::dem
