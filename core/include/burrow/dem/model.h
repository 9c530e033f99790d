#pragma once
// The immutable part of an LS-DEM simulation (docs/algorithms.md "Simulation"): bodies
// with their level-set shapes and mass properties, the contact and bond laws, the walls,
// gravity, damping and the time step. What changes while the simulation runs lives in
// DemState and in the Simulation itself (the split MuJoCo makes between mjModel and
// mjData), so one model can drive many runs and checkpoints hold only the changing part.

#include <cstdint>
#include <memory>
#include <vector>

#include "burrow/model/avatar.h"
#include "burrow/model/types.h"

namespace burrow::dem {

/// Per-node contact law between grains and between a grain and a wall.
struct ContactLaw {
  double normal_stiffness = 3e4;   ///< kn, N/m per node
  double shear_stiffness = 2.4e4;  ///< ks, N/m per node
  double friction = 0.45;          ///< Coulomb μ
  /// e of a pair's normal dashpot, 0 < e ≤ 1 (1: no dashpot): a pair rebounds with e
  /// whatever number of its nodes touch (contact_damping.h)
  double restitution = 0.4;
  /// The node count of the largest flat contact the time step must integrate stably with
  /// its dashpot: DemModel::validate refuses a step above largest_stable_time_step(), and
  /// a run reports contacts that exceed it (StepStatistics::contact_step_ratio).
  std::int64_t stable_contact_nodes = 1;
  /// Caltech's stability device: a pair with more nodes in contact than this has its force
  /// scaled by cap / count. 0 turns it off (the default).
  std::int64_t max_contact_nodes = 0;
  /// Both-way node tests: the slave's nodes are tested in the master's level set too, and
  /// every node's springs are halved, so that an edge or corner of the larger grain cannot
  /// sink between the smaller grain's nodes. false: the smaller grain's nodes only.
  bool both_ways = false;
};

/// Parallel-bond law (Potyondy & Cundall 2004) for moisture cohesion.
struct BondLaw {
  bool enabled = false;
  double normal_stiffness = 0;  ///< k̄n·A, N/m
  double shear_stiffness = 0;   ///< k̄s·A, N/m
  double area = 1e-6;           ///< A, m²; the bond radius is √(A/π)
  double normal_strength = 0;   ///< Cn, N: breaks when the peak tensile stress reaches Cn/A
  double shear_strength = 0;    ///< Cs, N: breaks when the peak shear stress reaches Cs/A
  double gap = 2.8e-4;          ///< m: bonds form between grains closer than this
  std::int64_t creation_interval_steps = 10;
};

/// Sleeping grains (docs/algorithms.md "Sleeping grains"). Ratios are of a body's
/// unbalanced force |contacts + bonds + gravity + external| to the mean contact force of the
/// step before.
struct SleepLaw {
  double velocity = 0;  ///< m/s, centre and |ω| × bounding radius; 0: never sleep (default)
  std::int64_t calm_steps = 100;  ///< consecutive calm steps before sleeping
  double sleep_ratio = 0.0025;    ///< calm only below this unbalanced ratio
  double wake_ratio = 0.005;      ///< a sleeping body wakes above this
};

/// FIRE relaxation (Bitzek et al. 2006) in place of the global damping: while the power
/// of the net forces on the bodies' motion is positive, every body's velocity is turned
/// toward its net force (mass-weighted: all bodies share one mixing rate), and the rate of
/// turning falls as long as the power stays positive; when the power turns negative, every
/// body stops. A search for the equilibrium, not a trajectory: the damping α is unused.
struct FireLaw {
  bool enabled = false;
  double mixing_start = 0.1;     ///< α_start: the first steps' share of the force's direction
  double mixing_decay = 0.99;    ///< f_α: the share's factor per step after `delay_steps`
  std::int64_t delay_steps = 5;  ///< N_min: steps of positive power before the share falls
  /// The step grows by `step_growth` a step after `delay_steps` of positive power, up to
  /// the model's time step, and shrinks by `step_shrink` when the power turns, down to
  /// `min_step_fraction` of it: a body stopped and pushed from rest is stable only below
  /// √2/ω, where the leapfrog is stable up to 2/ω.
  double step_growth = 1.1;
  double step_shrink = 0.5;
  double min_step_fraction = 0.02;
};

/// An analytic wall. Signed distance d(x) is positive on the sand's side.
struct Wall {
  enum class Kind : std::uint8_t {
    plane,         ///< d = normal·x − offset
    frustum_side,  ///< conical side of the paper's container, axis along +z through `center`
    /// a horizontal floor (the solid below z = center.z) with a vertical cylindrical hole
    /// of `hole_radius` about `center`: a silo's outlet (notes/science.md §4 (b))
    floor_with_hole,
  };
  Kind kind = Kind::plane;
  Vec3 normal{0, 0, 1};  ///< plane: unit normal pointing into the sand
  double offset = 0;     ///< plane: m
  Vec3 center{0, 0, 0};  ///< frustum: centre of the bottom disc (m)
  double bottom_radius = 0, top_radius = 0, height = 1;  ///< frustum: m; the cone continues above
  double tan_beta = 0, cos_beta = 1, sin_beta = 0;       ///< frustum: the side's tilt β
  double hole_radius = 0;                                ///< floor_with_hole: m
};

[[nodiscard]] Wall plane_wall(const Vec3& point, const Vec3& normal_into_sand);
/// The floor z = hole_center.z (solid below) pierced by a vertical hole of `hole_radius`
/// about hole_center: distances are exact — to the floor, to the hole's rim edge over the
/// hole, to the hole's wall inside it.
[[nodiscard]] Wall floor_with_hole_wall(const Vec3& hole_center, double hole_radius);
[[nodiscard]] Wall frustum_side_wall(const Vec3& bottom_center, double bottom_radius,
                                     double top_radius, double height);

/// The node skin the stages use (DemModel::node_skin), per smallest grain radius. Smaller
/// skins make shorter lists that must be made again more often; on the demo experiment's
/// packing 0.005–0.01 ran fastest, 0.05 took 30 % longer (docs/performance.md).
inline constexpr double node_skin_per_radius = 0.01;

struct DemModel {
  /// Level sets and nodes that bodies refer to by index (several bodies may share one).
  std::shared_ptr<const AvatarSet> shapes;
  // One entry per body:
  std::vector<std::uint32_t> shape;      ///< index into `shapes`
  std::vector<std::uint32_t> grain_row;  ///< GrainTable row, for reporting
  std::vector<double> mass;              ///< kg
  std::vector<Vec3> principal_inertia;   ///< kg·m², in the shape's principal frame
  std::vector<double> bounding_radius;   ///< m
  /// 1: kinematic — moves with the velocity it was given, whatever the forces (a clamp,
  /// a piston); contacts treat it as infinitely massive.
  std::vector<std::uint8_t> fixed;

  ContactLaw contact;
  BondLaw bonds;
  std::vector<Wall> walls;
  Vec3 gravity{0, 0, -9.81};    ///< m/s²
  double global_damping = 100;  ///< α, 1/s: v̇ = … − α v
  double time_step = 0;         ///< s
  double verlet_skin = 0;       ///< m: pairs are listed within r_a + r_b + skin
  /// m: each candidate pair keeps the list of master nodes that can reach the slave's
  /// surface before the pair's relative motion moves a node by this much, and tests only
  /// those until it does (docs/algorithms.md "Node lists"). The forces are the same as with
  /// 0, which tests every node at every step; a larger skin means longer lists rebuilt
  /// less often.
  double node_skin = 0;
  SleepLaw sleep;
  FireLaw fire;

  [[nodiscard]] std::size_t size() const { return shape.size(); }
  /// Appends a body using shape `shape_index` with the shape's mass and inertia.
  void add_body(std::uint32_t shape_index, std::uint32_t row, bool is_fixed = false);
  /// dt_crit = √(m_min / kn): the period of the stiffest single-node oscillator over 2π…
  /// the stability estimate the time step factor multiplies (lsdem.md).
  [[nodiscard]] double stability_time_step() const;
  /// The largest explicit step at which a flat contact of `contact.stable_contact_nodes`
  /// nodes between the two lightest bodies (one of them, when it meets a wall or a fixed
  /// body only) is stable with its dashpot: dashpot_stability_limit(ζ) √(m_eff / (N k)),
  /// k the stiffer of the node and bond springs (docs/algorithms.md "Contact damping").
  [[nodiscard]] double largest_stable_time_step() const;
  /// Throws ParameterError naming the value when a law, the step or a body is not
  /// physical (negative stiffness, NaN, a step above largest_stable_time_step(), no nodes).
  void validate() const;
};

}  // namespace burrow::dem
