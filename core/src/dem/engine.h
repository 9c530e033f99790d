#pragma once
// The engine's private data (Simulation::Impl) and the passes that operate on it, one
// file each: broad_phase.cpp, contact_kernel.cpp, bond_kernel.cpp, simulation.cpp
// (integration and orchestration), checkpoint.cpp.

#include <tbb/enumerable_thread_specific.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "burrow/dem/simulation.h"
#include "vec_math.h"

namespace burrow::dem {

namespace detail {

/// A shape's level set and nodes, resolved once so the kernels do no offset arithmetic.
struct ShapeRef {
  const float* phi = nullptr;
  std::int64_t nx = 0, ny = 0, nz = 0;
  double spacing = 0, inv_spacing = 0;
  Vec3 origin{};  ///< of sample (0,0,0) in the principal frame
  const std::array<float, 3>* nodes = nullptr;
  std::uint32_t node_count = 0;
  /// The same nodes as three coordinate arrays (x, then y, then z), each `lane_count`
  /// long, zero-padded to a multiple of 4: for the kernel's 4-wide pre-filter.
  const float* node_lanes = nullptr;
  std::uint32_t lane_count = 0;
  /// max |node| (m): how far a node moves when the shape turns by a unit rotation.
  double node_reach = 0;
  /// A bound on |∇φ| of the trilinear interpolant anywhere in the grid (dimensionless;
  /// 1.45–1.73 on segmented avatars, at most √3 for a signed distance): φ changes by at
  /// most this times a node's move.
  double phi_lipschitz = 0;
};

/// One node's shear spring, remembered between steps with the normal it was built for.
struct NodeSpring {
  std::uint32_t node = 0;
  Vec3 spring{};  ///< N, world, on the master (or on the grain, for a wall)
  Vec3 normal{};  ///< unit, world
  friend bool operator==(const NodeSpring&, const NodeSpring&) = default;
};

/// A node in a pair's node list, with its coordinates (master frame) copied in: the list
/// is read every step, and a node's three lanes lie on three different cache lines.
struct ListedNode {
  float x, y, z;
  std::uint32_t index;
};

/// A pair's node list (DemModel::node_skin) for one direction: the testing grain's nodes,
/// ascending, that can reach the other grain while the transform from the first's frame to
/// the second's (rotation, translation) moves no node by more than the skin. Every other
/// node is provably out of contact, so the forces are those of testing every node.
struct NodeList {
  std::vector<ListedNode> nodes;
  Mat3 rotation{};
  Vec3 translation{};
  bool valid = false;
};

/// Springs of nodes of the pair's slave tested in its master (both-way tests) carry this bit
/// in NodeSpring::node, so they sort after the master's own.
inline constexpr std::uint32_t reverse_node_bit = 0x80000000u;

struct Pair {
  std::uint32_t a = 0, b = 0;       ///< bodies, a < b
  std::vector<NodeSpring> springs;  ///< sorted by node
  std::vector<NodeSpring> scratch;  ///< reused: the next step's springs are built here
  /// The pair's result slot holds its last computed result (false for a pair new to the
  /// list): only then may two sleeping bodies skip computing it.
  bool computed = false;
  /// [0]: the master's nodes in the slave; [1]: the slave's in the master (both-way tests).
  NodeList lists[2];
};

/// A master node found inside the slave (or a wall) in the narrow phase's first pass: what
/// its force needs once the pair's touching nodes are counted.
struct NodeHit {
  std::uint32_t node;
  double depth;   ///< m, > 0
  Vec3 normal;    ///< unit, world, towards the master
  Vec3 arm;       ///< m, world: node − master's centre
  Vec3 velocity;  ///< m/s, master's node relative to the slave
};

struct PairSide;     // contact_kernel.cpp
struct PairScratch;  // contact_kernel.cpp

struct PairResult {
  Vec3 force_on_a{};                  ///< N
  Vec3 torque_on_a{}, torque_on_b{};  ///< N·m, about each centre of mass
  Vec3 weighted_point{};              ///< Σ |Fn| x over contacting nodes
  double weight = 0;                  ///< Σ |Fn|
  double elastic = 0;                 ///< J
  std::uint32_t nodes = 0;
  /// dt √(nodes kn / m_eff) over the dashpot's stability limit: above 1 the contact, taken
  /// as one spring of its touching nodes, is integrated unstably.
  double step_ratio = 0;
  double deepest = 0;  ///< m, the deepest touching node
  std::uint64_t tests = 0;
  std::uint32_t listed_nodes = 0;  ///< the pair's node list (0 when node lists are off)
  bool list_rebuilt = false;       ///< this step
};

struct WallPair {
  std::uint32_t body = 0, wall = 0;
  std::vector<NodeSpring> springs, scratch;
  bool computed = false;  ///< as Pair::computed
};

struct WallResult {
  Vec3 force{}, torque{};
  Vec3 weighted_point{};
  double weight = 0, elastic = 0;
  std::uint32_t nodes = 0;
  double step_ratio = 0;  ///< as PairResult::step_ratio
  double deepest = 0;     ///< m, as PairResult::deepest
};

/// A parallel bond. Attachment points and the creation normal are stored in each body's
/// principal frame, so they turn with the grains; the accumulated forces and moments are
/// world vectors carried with the bond plane.
struct Bond {
  std::uint32_t a = 0, b = 0;   ///< a < b
  Vec3 attach_a{}, attach_b{};  ///< m, body frames: the two closest points at creation
  Vec3 normal_a{}, normal_b{};  ///< unit, body frames: a → b at creation
  Vec3 normal{};                ///< unit, world, as of the last update
  double normal_force = 0;      ///< N on b along `normal` (negative: tension)
  Vec3 shear_force{};           ///< N on b
  double twist = 0;             ///< N·m on b about `normal`
  Vec3 bending{};               ///< N·m on b
  bool intact = true;
  friend bool operator==(const Bond&, const Bond&) = default;
};

struct BondResult {
  Vec3 force_on_b{}, torque_on_a{}, torque_on_b{};
  double elastic = 0;
};

/// Body → entries lists (compressed rows): entry = index << 1 | (1 when the body is the
/// pair's second member).
struct BodyLists {
  std::vector<std::uint32_t> offset;  ///< bodies + 1
  std::vector<std::uint32_t> entry;
};

}  // namespace detail

struct Simulation::Impl {
  // Not copyable: shapes[] point into node_lanes, which a copy would not carry along.
  Impl() = default;
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  DemModel model;
  DemState state;
  std::vector<detail::ShapeRef> shapes;
  std::vector<float> node_lanes;  ///< what shapes[].node_lanes points into
  /// 2ζ of the clamped dashpot whose pair rebounds with the set restitution: a pair of N
  /// touching nodes has γ = factor √(N kn m_eff), each node γ / N (contact_damping.h).
  double normal_damping_factor = 0;
  double dashpot_limit = 2;  ///< dashpot_stability_limit(ζ)

  // Per step, per body.
  std::vector<detail::Mat3> rotation;
  std::vector<Vec3> omega_world;
  std::vector<Vec3> net_force, net_torque;
  std::vector<double> body_translational, body_rotational, body_gravitational;

  std::vector<detail::Pair> pairs;
  std::vector<detail::PairResult> pair_results;
  std::vector<detail::WallPair> wall_pairs;
  std::vector<detail::WallResult> wall_results;
  std::vector<detail::Bond> bonds;  ///< sorted by (a, b); broken ones stay, blocking re-bonding
  std::vector<detail::BondResult> bond_results;
  std::vector<std::uint8_t> bond_pass_marks;  ///< create_bonds scratch, per candidate pair
  std::vector<detail::Bond> bond_pass_made;   ///< create_bonds scratch, per candidate pair
  detail::BodyLists body_pairs, body_walls, body_bonds;
  std::vector<Vec3> reference_position;  ///< at the last broad phase
  bool rebuild_needed = true;
  /// Mean contact force magnitude of the last step (N): what sleeping compares a body's
  /// unbalanced force with. Checkpointed, so a resumed run sleeps the same bodies.
  double mean_contact_force = 0;
  /// FIRE: whether it relaxes now (Simulation::set_fire_active), the current share of the
  /// force's direction, its current step (s), and how many steps in a row the power was
  /// positive. Checkpointed, so a resumed run relaxes the same way.
  bool fire_active = false;
  double fire_mixing = 0;
  double fire_step = 0;
  std::int64_t fire_positive_steps = 0;
  std::vector<double> fire_power, fire_speed2, fire_force2;  ///< per body, this step
  /// Sums over the force window (Simulation::restart_force_window): each body's unbalanced
  /// force, and the mean contact force of each step. Checkpointed.
  std::vector<Vec3> window_unbalanced;
  double window_contact_force = 0;

  Energies energies;
  StepStatistics statistics;
  /// Per worker thread: indices of the master's nodes inside the slave's bounding sphere (or
  /// within the bond gap of it, for bond creation).
  tbb::enumerable_thread_specific<std::vector<std::uint32_t>> near_nodes;
  /// Per worker thread: those nodes with their coordinates, when node lists are off.
  tbb::enumerable_thread_specific<std::vector<detail::ListedNode>> near_node_copies;
  /// Per worker thread: the touching nodes of the pair at hand (compute_*_contacts).
  tbb::enumerable_thread_specific<std::vector<detail::NodeHit>> node_hits;

  void resolve_shapes();
  void precompute_kinematics();
  [[nodiscard]] bool moved_past_skin() const;
  void rebuild_candidates();     // broad_phase.cpp
  void rebuild_pair_lists();     // broad_phase.cpp: body → pairs and walls
  void rebuild_bond_lists();     // broad_phase.cpp: body → bonds
  void compute_pair_contacts();  // contact_kernel.cpp
  void gather_pair_hits(const detail::PairSide& side, detail::PairResult& out,
                        std::vector<detail::NodeHit>& hits,
                        detail::PairScratch& scratch);  // contact_kernel.cpp
  void compute_wall_contacts();                         // contact_kernel.cpp
  void create_bonds();                                  // bond_kernel.cpp
  void update_bonds();                                  // bond_kernel.cpp
  /// Both bodies asleep since before the last step, and the result computed then is kept:
  /// it is what computing it again would give (nothing moved, both velocities zero).
  [[nodiscard]] bool resting(std::uint32_t a, std::uint32_t b) const {
    return state.sleep[a] == 2 && state.sleep[b] == 2;
  }
  /// The step being taken: FIRE's own while it relaxes, else the model's.
  [[nodiscard]] double step_size() const { return fire_active ? fire_step : model.time_step; }
  void sum_body_forces();                      // simulation.cpp
  void fire_mix(double& keep, double& steer);  // simulation.cpp
  void integrate();                            // simulation.cpp
  void sum_step_statistics();                  // simulation.cpp
  void one_step();
};

/// Signed distance from a wall (positive on the sand's side) and the unit normal into the
/// sand at `x`. Inline: it runs once per node of every grain near a wall.
inline double wall_distance(const Wall& wall, const Vec3& x, Vec3& normal_into_sand) {
  if (wall.kind == Wall::Kind::plane) {
    normal_into_sand = wall.normal;
    return detail::dot(wall.normal, x) - wall.offset;
  }
  if (wall.kind == Wall::Kind::floor_with_hole) {
    // In the (ρ, h) half-plane the solid is ρ ≥ R, h ≤ 0: its boundary is the floor, the
    // hole's wall and the rim corner between them.
    const double dx = x[0] - wall.center[0], dy = x[1] - wall.center[1];
    const double h = x[2] - wall.center[2];
    const double rho = std::sqrt(dx * dx + dy * dy);
    const double inv = rho > 0 ? 1 / rho : 0;
    const double rx = rho > 0 ? dx * inv : 1, ry = dy * inv;  // ρ̂
    const double beyond = rho - wall.hole_radius;             // > 0 over the floor
    if (h >= 0 && beyond >= 0) {
      normal_into_sand = {0, 0, 1};
      return h;
    }
    if (h >= 0) {  // over the hole: the rim edge is nearest
      const double d = std::sqrt(beyond * beyond + h * h);
      const double s = d > 0 ? 1 / d : 0;
      normal_into_sand = {beyond * rx * s, beyond * ry * s, d > 0 ? h * s : 1};
      return d;
    }
    if (beyond < 0) {  // inside the hole, below the floor's top: its wall is nearest
      normal_into_sand = {-rx, -ry, 0};
      return -beyond;
    }
    // Inside the solid: out through the nearer of the floor and the hole's wall.
    if (-h <= beyond) {
      normal_into_sand = {0, 0, 1};
      return h;
    }
    normal_into_sand = {-rx, -ry, 0};
    return -beyond;
  }
  // Cone R(z) = R0 + (z − z0) tan β: in the (ρ, z) half-plane the wall is a line, and the
  // distance to it is (R(z) − ρ) cos β, with inward normal (−cos β ρ̂ + sin β ẑ).
  const double dx = x[0] - wall.center[0], dy = x[1] - wall.center[1];
  const double rho = std::sqrt(dx * dx + dy * dy);
  const double radius = wall.bottom_radius + (x[2] - wall.center[2]) * wall.tan_beta;
  const double inv = rho > 0 ? 1 / rho : 0;
  normal_into_sand = {-wall.cos_beta * (rho > 0 ? dx * inv : 1), -wall.cos_beta * dy * inv,
                      wall.sin_beta};
  return (radius - rho) * wall.cos_beta;
}

}  // namespace burrow::dem
