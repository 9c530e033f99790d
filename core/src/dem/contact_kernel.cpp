// Narrow phase: the master's surface nodes in the slave's level set (grain–grain) or in
// a wall's analytic distance (grain–wall), with the per-node contact law of lsdem.md.

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "engine.h"
#include "nodes_in_sphere.h"
#include "parallel.h"
#include "trilinear_cell.h"

namespace burrow::dem {

using namespace detail;

namespace {

struct LevelSetHit {
  double phi;
  Vec3 gradient;  ///< continuous across cells (continuous_gradient), shape frame (per m)
};

/// φ of the trilinear interpolant at `p` (shape frame), and the continuous gradient. False — no
/// contact possible — when p is outside the grid, or the nearest sample is more than a cell outside
/// the surface (the early rejection that keeps most node tests to one load).
inline bool sample_level_set(const ShapeRef& s, const Vec3& p, LevelSetHit& hit) {
  const double gx = (p[0] - s.origin[0]) * s.inv_spacing;
  const double gy = (p[1] - s.origin[1]) * s.inv_spacing;
  const double gz = (p[2] - s.origin[2]) * s.inv_spacing;
  if (!(gx >= 0 && gy >= 0 && gz >= 0))
    return false;
  const auto i = static_cast<std::int64_t>(gx), j = static_cast<std::int64_t>(gy),
             k = static_cast<std::int64_t>(gz);
  if (i >= s.nx - 1 || j >= s.ny - 1 || k >= s.nz - 1)
    return false;
  const double fx = gx - static_cast<double>(i), fy = gy - static_cast<double>(j),
               fz = gz - static_cast<double>(k);
  const std::int64_t sy = s.nx, sz = s.nx * s.ny;
  const float* c = s.phi + i + sy * j + sz * k;
  const std::int64_t nearest = (fx > 0.5 ? 1 : 0) + (fy > 0.5 ? sy : 0) + (fz > 0.5 ? sz : 0);
  if (c[nearest] > s.spacing)
    return false;
  const TrilinearCell cell(s, i, j, k, fx, fy, fz);
  hit.phi = cell.value();
  if (hit.phi >= 0)
    return true;
  hit.gradient = s.inv_spacing * continuous_gradient(s, i, j, k, fx, fy, fz);
  return true;
}

/// The per-node law: normal spring and its share of the pair's dashpot along `n` (unit,
/// pointing towards the body the force acts on), clamped at zero so that the dashpot never
/// pulls; shear spring carried from `previous` (may be null) with the Coulomb cap μ Fn.
struct NodeForce {
  Vec3 force;
  NodeSpring spring;
  double normal_magnitude;
  double elastic;
};

inline NodeForce node_law(const ContactLaw& law, double damping, double dt, double depth,
                          const Vec3& n, const Vec3& relative_velocity, std::uint32_t node,
                          const NodeSpring* previous) {
  const double vn = dot(relative_velocity, n);
  const double fn = std::max(0.0, law.normal_stiffness * depth - damping * vn);
  Vec3 spring =
      previous != nullptr ? rotate_between(previous->spring, previous->normal, n) : Vec3{0, 0, 0};
  const Vec3 vt = relative_velocity - vn * n;
  spring -= (law.shear_stiffness * dt) * vt;
  spring -= dot(spring, n) * n;
  const double cap = law.friction * fn;
  const double s2 = norm2(spring);
  if (s2 > cap * cap)
    spring = s2 > 0 ? (cap / std::sqrt(s2)) * spring : Vec3{0, 0, 0};
  double elastic = 0.5 * law.normal_stiffness * depth * depth;
  if (law.shear_stiffness > 0)
    elastic += 0.5 * norm2(spring) / law.shear_stiffness;
  return {fn * n + spring, {node, spring, n}, fn, elastic};
}

/// The dashpot of each of a pair's `nodes` touching nodes: the pair's 2ζ√(N kn m_eff)
/// shared evenly, so that the pair rebounds with the set restitution whatever N is
/// (`factor` = 2ζ).
inline double node_damping(double factor, double stiffness, double m_eff, std::uint32_t nodes) {
  return nodes > 0 ? factor * std::sqrt(stiffness * m_eff / static_cast<double>(nodes)) : 0;
}

/// Caltech's stability device: the factor on a pair's force when more than
/// `max_contact_nodes` nodes touch (1 when the cap is off or not reached).
inline double node_cap_scale(const ContactLaw& law, std::uint32_t nodes) {
  if (law.max_contact_nodes <= 0 || nodes <= static_cast<std::uint64_t>(law.max_contact_nodes))
    return 1;
  return static_cast<double>(law.max_contact_nodes) / nodes;
}

/// Finds the spring of `node` in a node-sorted history, advancing `cursor`.
inline const NodeSpring* find_spring(const std::vector<NodeSpring>& history, std::size_t& cursor,
                                     std::uint32_t node) {
  while (cursor < history.size() && history[cursor].node < node)
    ++cursor;
  return cursor < history.size() && history[cursor].node == node ? &history[cursor] : nullptr;
}

/// Whether the pair's node list still covers every node that can touch: no node has moved
/// by more than the skin in the slave's frame since the list was made. A node n moves by
/// (M − M₀)·n + (t − t₀), at most ‖M − M₀‖_F |n| + |t − t₀|; 0.999 leaves room for rounding.
inline bool list_still_holds(const NodeList& list, const Mat3& M, const Vec3& t, double node_reach,
                             double skin) {
  if (!list.valid)
    return false;
  double turned2 = 0;
  for (int e = 0; e < 9; ++e)
    turned2 += (M[e] - list.rotation[e]) * (M[e] - list.rotation[e]);
  return norm(t - list.translation) + std::sqrt(turned2) * node_reach <= 0.999 * skin;
}

/// Whether a node at `q` (slave frame) may come into contact after moving by at most
/// `skin`: not when it stays outside the slave's grid, nor when φ there exceeds what the
/// move could take off it (Lipschitz bound), so that φ stays positive.
inline bool may_touch(const ShapeRef& s, const Vec3& q, double skin) {
  const double gx = (q[0] - s.origin[0]) * s.inv_spacing;
  const double gy = (q[1] - s.origin[1]) * s.inv_spacing;
  const double gz = (q[2] - s.origin[2]) * s.inv_spacing;
  const double top[3] = {static_cast<double>(s.nx - 1), static_cast<double>(s.ny - 1),
                         static_cast<double>(s.nz - 1)};
  const double g[3] = {gx, gy, gz};
  double outside2 = 0;  // squared distance to the grid's box, in cells
  for (int d = 0; d < 3; ++d) {
    const double beyond = g[d] < 0 ? -g[d] : g[d] >= top[d] ? g[d] - top[d] : 0;
    outside2 += beyond * beyond;
  }
  if (outside2 > 0)
    return outside2 * s.spacing * s.spacing <= skin * skin * (1 + 1e-6);
  // Inside the box (on its far faces the sample test rejects anyway; the cell below holds φ).
  const auto i = std::min(static_cast<std::int64_t>(gx), s.nx - 2),
             j = std::min(static_cast<std::int64_t>(gy), s.ny - 2),
             k = std::min(static_cast<std::int64_t>(gz), s.nz - 2);
  const double phi_limit = s.phi_lipschitz * skin * (1 + 1e-6);
  const TrilinearCell cell(s, i, j, k, gx - static_cast<double>(i), gy - static_cast<double>(j),
                           gz - static_cast<double>(k));
  return cell.value() <= phi_limit;
}

/// Makes the pair's node list for the transform (M, t): the master's nodes within the
/// slave's bounding sphere grown by the skin that `may_touch` keeps.
void build_node_list(NodeList& list, const ShapeRef& master, const ShapeRef& slave, const Mat3& M,
                     const Vec3& t, double slave_radius, double skin,
                     std::vector<std::uint32_t>& near) {
  const double reach = slave_radius + skin;
  const std::uint32_t count =
      nodes_in_sphere(master, M, t, static_cast<float>(reach * reach * (1 + 1e-4)), near);
  const float* xs_lane = master.node_lanes;
  const float* ys_lane = xs_lane + master.lane_count;
  const float* zs_lane = ys_lane + master.lane_count;
  list.nodes.clear();
  for (std::uint32_t j = 0; j < count; ++j) {
    const std::uint32_t k = near[j];
    const Vec3 q = mul(M, Vec3{xs_lane[k], ys_lane[k], zs_lane[k]}) + t;
    if (norm2(q) <= reach * reach && may_touch(slave, q, skin))
      list.nodes.push_back({xs_lane[k], ys_lane[k], zs_lane[k], k});
  }
  list.rotation = M;
  list.translation = t;
  list.valid = true;
}

}  // namespace

namespace detail {

/// One direction of a grain pair's narrow phase: the nodes of `tester` (body `m`) that lie
/// inside the level set of `target` (body `s`), appended to `hits` with `tag` or-ed into
/// their node index. Uses and refreshes `list` when node lists are on (skin > 0).
struct PairSide {
  std::uint32_t m, s;
  const ShapeRef* tester;
  const ShapeRef* target;
  NodeList* list;
  std::uint32_t tag;
};

/// A worker thread's buffers for the narrow phase (Simulation::Impl's per-thread ones).
struct PairScratch {
  std::vector<std::uint32_t>& near;
  std::vector<ListedNode>& listed;
};

}  // namespace detail

void Simulation::Impl::gather_pair_hits(const PairSide& side, PairResult& out,
                                        std::vector<NodeHit>& hits, PairScratch& scratch) {
  const std::uint32_t m = side.m, s = side.s;
  const ShapeRef& master = *side.tester;
  const ShapeRef& slave = *side.target;
  const Vec3& xm = state.position[m];
  const Vec3& xs = state.position[s];
  const double rs = model.bounding_radius[s];
  const Mat3& Rm = rotation[m];
  const Mat3& Rs = rotation[s];
  const Mat3 M = transposed_times(Rs, Rm);  // tester's frame → target's frame
  const Vec3 t = mul_transposed(Rs, xm - xs);
  const double rs2 = rs * rs;
  const ListedNode* list = nullptr;
  std::uint32_t list_count = 0;
  if (model.node_skin > 0) {
    if (!list_still_holds(*side.list, M, t, master.node_reach, model.node_skin)) {
      build_node_list(*side.list, master, slave, M, t, rs, model.node_skin, scratch.near);
      out.list_rebuilt = true;
    }
    list = side.list->nodes.data();
    list_count = static_cast<std::uint32_t>(side.list->nodes.size());
    out.listed_nodes += list_count;
  } else {
    std::vector<std::uint32_t>& near = scratch.near;
    std::vector<ListedNode>& listed = scratch.listed;
    list_count = nodes_in_sphere(master, M, t, static_cast<float>(rs2 * (1 + 1e-4)), near);
    listed.resize(list_count);
    const float* xs_lane = master.node_lanes;
    const float* ys_lane = xs_lane + master.lane_count;
    const float* zs_lane = ys_lane + master.lane_count;
    for (std::uint32_t j = 0; j < list_count; ++j) {
      const std::uint32_t k = near[j];
      listed[j] = {xs_lane[k], ys_lane[k], zs_lane[k], k};
    }
    list = listed.data();
  }
  for (std::uint32_t j = 0; j < list_count; ++j) {
    const Vec3 node{list[j].x, list[j].y, list[j].z};
    const Vec3 q = mul(M, node) + t;
    if (norm2(q) > rs2)
      continue;
    ++out.tests;
    LevelSetHit hit;
    if (!sample_level_set(slave, q, hit) || hit.phi >= 0)
      continue;
    const double g = norm(hit.gradient);
    if (!(g > 0))
      continue;
    const Vec3 arm_m = mul(Rm, node);
    const Vec3 arm_s = arm_m + (xm - xs);
    const Vec3 v = (state.velocity[m] + cross(omega_world[m], arm_m)) -
                   (state.velocity[s] + cross(omega_world[s], arm_s));
    hits.push_back({list[j].index | side.tag, -hit.phi, mul(Rs, (1 / g) * hit.gradient), arm_m, v});
  }
}

void Simulation::Impl::compute_pair_contacts() {
  const double dt = step_size();
  const bool both_ways = model.contact.both_ways;
  // Both-way tests halve every node's springs, so that a contact seen from both sides
  // weighs what it weighs seen from one (lsdem.md "Contact").
  ContactLaw law = model.contact;
  if (both_ways) {
    law.normal_stiffness *= 0.5;
    law.shear_stiffness *= 0.5;
  }
  parallel::for_each(tbb::blocked_range<std::size_t>(0, pairs.size(), 16), [&](const auto& range) {
    // One lookup of this thread's buffers a range, not a pair.
    std::vector<NodeHit>& hits = node_hits.local();
    PairScratch scratch{near_nodes.local(), near_node_copies.local()};
    for (std::size_t p = range.begin(); p < range.end(); ++p) {
      Pair& pair = pairs[p];
      PairResult& out = pair_results[p];
      if (pair.computed && resting(pair.a, pair.b)) {
        out.list_rebuilt = false;
        continue;
      }
      pair.computed = true;
      out = PairResult{};
      // The smaller grain is the master: with equal node counts its nodes are the denser
      // sampling of the contact region (LAMMPS and YADE choose the same); ties → lower index.
      const bool master_is_a = model.bounding_radius[pair.a] <= model.bounding_radius[pair.b];
      const std::uint32_t m = master_is_a ? pair.a : pair.b, s = master_is_a ? pair.b : pair.a;
      const Vec3& xm = state.position[m];
      const Vec3& xs = state.position[s];
      const double rm = model.bounding_radius[m], rs = model.bounding_radius[s];
      if (norm2(xm - xs) > (rm + rs) * (rm + rs)) {
        pair.springs.clear();
        continue;
      }
      const double m_eff = model.fixed[m] ? model.mass[s]
                           : model.fixed[s]
                               ? model.mass[m]
                               : model.mass[m] * model.mass[s] / (model.mass[m] + model.mass[s]);
      hits.clear();
      // First the touching nodes, then their forces: each node's share of the pair's
      // dashpot depends on how many touch.
      gather_pair_hits({m, s, &shapes[model.shape[m]], &shapes[model.shape[s]], &pair.lists[0], 0},
                       out, hits, scratch);
      const auto forward = static_cast<std::uint32_t>(hits.size());
      if (both_ways)
        gather_pair_hits({s, m, &shapes[model.shape[s]], &shapes[model.shape[m]], &pair.lists[1],
                          reverse_node_bit},
                         out, hits, scratch);
      const auto touching = static_cast<std::uint32_t>(hits.size());
      const double damping =
          node_damping(normal_damping_factor, law.normal_stiffness, m_eff, touching);
      pair.scratch.clear();
      std::size_t cursor = 0;
      Vec3 force{}, torque_m{}, torque_s{};  // on the master, about each centre
      for (std::uint32_t h = 0; h < touching; ++h) {
        const NodeHit& hit = hits[h];
        const NodeForce f = node_law(law, damping, dt, hit.depth, hit.normal, hit.velocity,
                                     hit.node, find_spring(pair.springs, cursor, hit.node));
        // A reverse hit is a slave's node in the master: its force acts on the slave.
        const bool on_master = h < forward;
        const Vec3 on_m = on_master ? f.force : -f.force;
        const Vec3 x = hit.arm + (on_master ? xm : xs);
        torque_m += cross(x - xm, on_m);
        torque_s -= cross(x - xs, on_m);
        force += on_m;
        out.weighted_point += f.normal_magnitude * x;
        out.weight += f.normal_magnitude;
        out.elastic += f.elastic;
        out.deepest = std::max(out.deepest, hit.depth);
        pair.scratch.push_back(f.spring);
      }
      std::swap(pair.springs, pair.scratch);
      out.nodes = touching;
      out.step_ratio = touching > 0
                           ? dt * std::sqrt(law.normal_stiffness * touching / m_eff) / dashpot_limit
                           : 0;
      if (const double scale = node_cap_scale(model.contact, out.nodes); scale < 1) {
        force = scale * force;
        torque_m = scale * torque_m;
        torque_s = scale * torque_s;
      }
      out.force_on_a = master_is_a ? force : -force;
      out.torque_on_a = master_is_a ? torque_m : torque_s;
      out.torque_on_b = master_is_a ? torque_s : torque_m;
    }
  });
}

void Simulation::Impl::compute_wall_contacts() {
  const double dt = step_size();
  parallel::for_each(
      tbb::blocked_range<std::size_t>(0, wall_pairs.size(), 8), [&](const auto& range) {
        std::vector<NodeHit>& hits = node_hits.local();
        for (std::size_t p = range.begin(); p < range.end(); ++p) {
          WallPair& pair = wall_pairs[p];
          WallResult& out = wall_results[p];
          const std::uint32_t i = pair.body;
          if (pair.computed && state.sleep[i] == 2)
            continue;
          pair.computed = true;
          out = WallResult{};
          const Wall& wall = model.walls[pair.wall];
          const Vec3& xc = state.position[i];
          Vec3 center_normal;
          if (wall_distance(wall, xc, center_normal) > model.bounding_radius[i]) {
            pair.springs.clear();
            continue;
          }
          const ShapeRef& shape = shapes[model.shape[i]];
          const Mat3& R = rotation[i];
          pair.scratch.clear();
          hits.clear();
          // Cheap rejection against the tangent plane at the centre, in the body frame: for a
          // plane it is exact; for the cone the surface departs from that plane by at most
          // r² / (R − r) over the grain (R the wall's radius there), a margin kept twice over.
          const double d_center = wall_distance(wall, xc, center_normal);
          const Vec3 normal_body = mul_transposed(R, center_normal);
          double margin = 0;
          if (wall.kind == Wall::Kind::floor_with_hole) {
            margin = 1e300;  // not a plane near the hole: test every node
          } else if (wall.kind == Wall::Kind::frustum_side) {
            const double r = model.bounding_radius[i];
            const double wall_radius =
                wall.bottom_radius + (xc[2] - wall.center[2]) * wall.tan_beta - r;
            margin = wall_radius > r ? 2 * r * r / wall_radius : 1e300;
          }
          for (std::uint32_t k = 0; k < shape.node_count; ++k) {
            const auto& nk = shape.nodes[k];
            const Vec3 body{nk[0], nk[1], nk[2]};
            if (d_center + dot(normal_body, body) > margin)
              continue;
            const Vec3 arm = mul(R, body);
            Vec3 n;
            const double d = wall_distance(wall, arm + xc, n);
            if (d >= 0)
              continue;
            hits.push_back({k, -d, n, arm, state.velocity[i] + cross(omega_world[i], arm)});
          }
          const auto touching = static_cast<std::uint32_t>(hits.size());
          const double m = model.mass[i];
          const double damping =
              node_damping(normal_damping_factor, model.contact.normal_stiffness, m, touching);
          std::size_t cursor = 0;
          for (const NodeHit& h : hits) {
            const NodeForce f = node_law(model.contact, damping, dt, h.depth, h.normal, h.velocity,
                                         h.node, find_spring(pair.springs, cursor, h.node));
            out.force += f.force;
            out.torque += cross(h.arm, f.force);
            out.weighted_point += f.normal_magnitude * (h.arm + xc);
            out.weight += f.normal_magnitude;
            out.elastic += f.elastic;
            out.deepest = std::max(out.deepest, h.depth);
            pair.scratch.push_back(f.spring);
          }
          out.nodes = touching;
          out.step_ratio =
              touching > 0
                  ? dt * std::sqrt(model.contact.normal_stiffness * touching / m) / dashpot_limit
                  : 0;
          std::swap(pair.springs, pair.scratch);
          if (const double scale = node_cap_scale(model.contact, out.nodes); scale < 1) {
            out.force = scale * out.force;
            out.torque = scale * out.torque;
          }
        }
      });
}

}  // namespace burrow::dem
