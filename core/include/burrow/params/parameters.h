#pragma once
// Every tunable of every stage, with units and the paper's defaults
// (Buarque de Macedo et al., PNAS 2021, and its SI; see docs/algorithms.md).
//
// Values are SI unless the name carries a unit (`gap_mm`). `visit_parameters` is the one
// list of parameters: TOML input/output, validation, the app's forms and the project
// file all walk it, so a parameter is added in exactly one place.

#include <cstdint>
#include <limits>
#include <string>
#include <string_view>

namespace burrow {

struct NormalisationParameters {
  double pore_grey = 64;    ///< grey value the pore peak maps to (spam's convention)
  double solid_grey = 191;  ///< grey value the solid peak maps to
  friend bool operator==(const NormalisationParameters&, const NormalisationParameters&) = default;
};

struct SegmentationParameters {
  double h_maxima_voxels = 1.5;         ///< h of the h-maxima markers on the distance map
  std::int64_t min_grain_voxels = 200;  ///< smaller labels are specks and are removed
  double porosity_window_mm = 5;        ///< edge of the porosity field's cubic windows
  /// Repair of cut and merged grains (segment::repair_labels, LabelRepairOptions).
  double repair_merge_face_fraction = 1.0;
  double repair_split_excess = 0.15;
  double repair_split_h_voxels = 0.5;
  /// Block-wise watershed (segment_scan): slabs of z slices, each grown by an overlap.
  std::int64_t block_slices = 0;           ///< slices a block owns; 0: as block_memory_gb allows
  std::int64_t block_overlap_voxels = 72;  ///< slices added below and above every block
  double block_memory_gb = 10;             ///< working memory of the blocks run at once
  std::int64_t parallel_blocks = 2;        ///< blocks whose watersheds run at once
  /// Non-local means before the segmentation (segment::non_local_means); off by default,
  /// see docs/performance.md for what it costs and buys.
  std::int64_t denoise_patch_radius_voxels = 0;
  std::int64_t denoise_search_radius_voxels = 2;
  double denoise_strength = 1.0;  ///< h of the patch weights, in units of the noise's σ
  friend bool operator==(const SegmentationParameters&, const SegmentationParameters&) = default;
};

struct AvatarParameters {
  double min_cells_per_radius = 10;  ///< grid spacing ≤ grain radius / this
  std::int64_t surface_nodes = 500;  ///< nodes per grain, spread evenly over the surface
  /// Half-width of the smoothed Heaviside of the mass integration, in level-set grid cells
  /// (the Caltech grids, and the paper's "about one voxel", have one cell per voxel).
  double heaviside_width_cells = 1.0;
  double smoothing_voxels = 0.5;               ///< σ of the Gaussian that smooths a grain's voxels
  double max_initial_overlap_fraction = 0.05;  ///< of the radius; more is contracted away
  friend bool operator==(const AvatarParameters&, const AvatarParameters&) = default;
};

struct RemovalParameters {
  double grey_threshold = 128;           ///< removed when the mean core grey falls below
  std::int64_t core_erosion_voxels = 1;  ///< erosion of the grain before averaging
  bool confirm_next_frame = false;       ///< require the next frame to agree
  double frame_interval_minutes = 10;    ///< time between frames (the paper's scans)
  friend bool operator==(const RemovalParameters&, const RemovalParameters&) = default;
};

struct TunnelParameters {
  std::int64_t samples = 300;                ///< spline points, uniform in arc length
  double cross_section_half_width_mm = 2.3;  ///< centroids this close to the plane count
  double surface_distance_mm = 2.8;          ///< kept grains this close are surface grains
  /// Removed grains this close inside a section's wall, and kept ones this close outside
  /// it, still push it (tunnel::wall_radius).
  double wall_margin_mm = 0.4;
  /// How many grains each kept grain of the table stands for in the wall radius; 0:
  /// estimated from the table (tunnel::DugSpace::kept_grain_weight).
  double kept_grain_weight = 0;
  double cluster_link_mm = 7;  ///< removed grains of one frame closer than this: one cluster
  double track_link_mm = 12;   ///< a cluster this close to a tunnel's front continues it
  /// A tunnel's front: its grains removed in its last this many active frames (0: all).
  std::int64_t front_frames = 3;
  double min_branch_mm = 15;  ///< a branch of a tunnel's tree this long is a tunnel of its own
  /// A centreline that climbs again by this much after its lowest point is two tunnels dug
  /// down from the surface whose bottoms met.
  double min_climb_mm = 10;
  /// At a junction of a tunnel's tree, the arms' directions are taken over this length.
  double junction_look_mm = 10;
  /// A branch goes on across a centreline into an arm that turns less than this from it.
  double junction_max_turn_deg = 60;
  double knot_spacing_mm = 5;   ///< about one knot per this length of tunnel (at least 4)
  std::int64_t min_grains = 6;  ///< fewer removed grains do not make a tunnel
  double smoothing = 0.1;       ///< P-spline penalty of the fit, relative (0: least squares)
  double surface_layer_mm = 3;  ///< removed grains this close to the sand surface: clearing
  double straight_tolerance_mm = 1.15;  ///< a straight stretch keeps its samples this close
  double min_straight_mm = 5;           ///< shorter stretches merge into a neighbour
  /// The fitted centreline is refitted as straight pieces against the walls
  /// (tunnel::fit_straight_walls), cut where a simplification with this tolerance cuts it;
  /// 0: not refitted.
  double wall_fit_tolerance_mm = 1.5;
  double wall_fit_stiffness = 0.35;       ///< how firmly the pieces' corners stay (relative)
  double wall_fit_knot_spacing_mm = 2.5;  ///< knots of the refitted spline, about this apart
  friend bool operator==(const TunnelParameters&, const TunnelParameters&) = default;
};

struct DemParameters {
  double density = 2650;                   ///< kg/m³
  double normal_stiffness = 3e4;           ///< kn, N/m per node
  double shear_to_normal_stiffness = 0.8;  ///< ks / kn
  double friction = 0.45;                  ///< Coulomb coefficient μ
  double global_damping = 100;             ///< α, 1/s
  double restitution = 0.4;                ///< e of a contact (the pair's normal dashpot)
  double time_step_factor = 0.2;           ///< dt = f √(m_min / kn)
  double time_step = 0;   ///< s; > 0 overrides the factor (refused above the limit)
  double gravity = 9.81;  ///< m/s², along −z
  /// Equilibrium when the kinetic energy is below this, in the paper's kg·voxel²/s²
  /// (converted to J with the avatars' voxel size).
  double kinetic_energy_threshold_kg_vox2_per_s2 = 5;
  double unbalanced_force_tolerance = 0.01;
  /// A frame's equilibrium also needs the largest unbalanced force ratio (averaged over a
  /// check's 100 steps) below `unbalanced_force_tolerance`, not only the paper's
  /// kinetic-energy criterion. On by default, and always under FIRE: alone, the kinetic
  /// energy is below the paper's threshold at the first check after a removal, before the
  /// grains around it have started to fall (docs/algorithms.md "The excavation protocol").
  bool force_balance_criterion = true;
  std::int64_t max_contact_nodes = 0;  ///< Caltech's cap of nodes per pair; 0 = off
  /// The flat contact, in touching nodes, that the step must integrate stably with its
  /// dashpot (dem::ContactLaw::stable_contact_nodes); a step above that is refused.
  std::int64_t stable_contact_nodes = 24;
  /// Both-way node tests (dem::ContactLaw::both_ways): each grain's nodes in the other's
  /// level set, every node's springs halved, so that an edge of the larger grain cannot
  /// sink between the smaller one's nodes. On by default: it costs 4 % of the throughput
  /// (docs/performance.md "Both-way node tests").
  bool both_way_contacts = true;
  /// A run stops (exit 1) when two grains, or a grain and a wall, overlap by more than
  /// this fraction of the smallest grain's bounding radius: no packing at rest does.
  double max_overlap_fraction = 0.25;
  std::int64_t max_steps_per_frame = 2'000'000;
  /// Sleeping (docs/algorithms.md "Sleeping grains"): a grain whose centre and rim move
  /// slower than this and whose unbalanced force stays below a quarter of
  /// `unbalanced_force_tolerance` for `sleep_steps` steps is no longer integrated, and its
  /// contacts with other sleeping grains keep their last force; it wakes when its
  /// unbalanced force passes half the tolerance. 0 turns sleeping off.
  double sleep_velocity = 0;       ///< m/s (an option: 1e-4 is a choice that worked)
  std::int64_t sleep_steps = 100;  ///< consecutive calm steps before a grain sleeps
  /// `simulate` reaches each frame's equilibrium by the paper's damped dynamics (α =
  /// dem.global_damping, restitution dem.restitution) until its kinetic-energy criterion;
  /// `true` searches for it by FIRE relaxation instead (docs/algorithms.md "Reaching
  /// equilibrium"), the damped dynamics taking over a frame where FIRE stalls. Both reach
  /// rest states side by side in docs/performance.md "Protocols side by side".
  bool fire_relaxation = false;
  friend bool operator==(const DemParameters&, const DemParameters&) = default;
};

struct BondParameters {
  bool enabled = true;
  double surface_tension = 0.073;         ///< σ, N/m (water)
  double water_content = 0.03;            ///< ω, mass fraction
  double specific_gravity = 2.65;         ///< Gs of the grains
  double grain_diameter_mm = 2.3;         ///< d in the capillary formula
  double normal_strength_factor = 2;      ///< Cn = factor · C
  double shear_to_normal_strength = 0.8;  ///< Cs / Cn
  double area_mm2 = 1;                    ///< bond cross-section A
  /// Bond normal stiffness k̄n·A = factor · C / ℓ with ℓ the reference scan's voxel: the
  /// paper's "kn = 2C" is a number in the Caltech code's kg–voxel–s units (a bond
  /// stretched by one voxel carries 2C).
  double stiffness_factor = 2;
  double shear_to_normal_stiffness = 0.8;  ///< k̄s / k̄n
  double gap_mm = 0.28;                    ///< bonds form between grains closer than this
  std::int64_t creation_interval_steps = 10;
  friend bool operator==(const BondParameters&, const BondParameters&) = default;
};

struct Parameters {
  NormalisationParameters normalisation;
  SegmentationParameters segmentation;
  AvatarParameters avatar;
  RemovalParameters removal;
  TunnelParameters tunnel;
  DemParameters dem;
  BondParameters bonds;
  std::uint64_t seed = 1;  ///< random seed of every stochastic step
  friend bool operator==(const Parameters&, const Parameters&) = default;
};

/// What a parameter is, for files, forms and messages.
struct ParameterSpec {
  std::string_view key;   ///< "dem.friction"
  std::string_view unit;  ///< "N/m", "mm", "1" for dimensionless
  std::string_view description;
  double min = -std::numeric_limits<double>::infinity();  ///< inclusive bounds
  double max = std::numeric_limits<double>::infinity();
};

/// Calls `visit(spec, field)` for every parameter, field being double&, std::int64_t&,
/// bool& or std::uint64_t& (const when `P` is const).
template <typename P, typename Visitor>
void visit_parameters(P& p, Visitor&& visit) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  // Top-level keys first: in TOML they must precede the first table.
  visit(ParameterSpec{"seed", "1", "random seed of every stochastic step", 0, inf}, p.seed);
  auto& n = p.normalisation;
  visit(ParameterSpec{"normalisation.pore_grey", "grey",
                      "grey value of the pore peak after normalisation", 0, 255},
        n.pore_grey);
  visit(ParameterSpec{"normalisation.solid_grey", "grey",
                      "grey value of the solid peak after normalisation", 0, 255},
        n.solid_grey);
  auto& s = p.segmentation;
  visit(ParameterSpec{"segmentation.h_maxima_voxels", "voxel",
                      "h of the h-maxima markers on the distance map", 0, 100},
        s.h_maxima_voxels);
  visit(ParameterSpec{"segmentation.min_grain_voxels", "voxel",
                      "labels with fewer voxels are removed as specks", 1, inf},
        s.min_grain_voxels);
  visit(ParameterSpec{"segmentation.porosity_window_mm", "mm",
                      "edge of the cubic windows of the porosity field", 1e-3, 1e4},
        s.porosity_window_mm);
  visit(ParameterSpec{"segmentation.repair_merge_face_fraction", "1",
                      "labels sharing a face larger than this fraction of the smaller one's "
                      "cross-section are one grain cut in two",
                      0, inf},
        s.repair_merge_face_fraction);
  visit(ParameterSpec{"segmentation.repair_split_excess", "1",
                      "a label whose inertia-equivalent ellipsoid is this much larger than it "
                      "is re-split as two grains or more",
                      0, inf},
        s.repair_split_excess);
  visit(ParameterSpec{"segmentation.repair_split_h_voxels", "voxel",
                      "h of the markers that re-split a suspected merge", 0, 100},
        s.repair_split_h_voxels);
  visit(ParameterSpec{"segmentation.block_slices", "slice",
                      "z slices each block of the watershed owns (0 = as many as "
                      "segmentation.block_memory_gb allows; the whole scan when it fits)",
                      0, inf},
        s.block_slices);
  visit(ParameterSpec{"segmentation.block_overlap_voxels", "voxel",
                      "slices each block reads below and above the slices it owns; at least "
                      "the largest grain's height plus a few voxels",
                      0, inf},
        s.block_overlap_voxels);
  visit(ParameterSpec{"segmentation.block_memory_gb", "GB",
                      "working memory the blocks of the watershed that run at once may use "
                      "together (10 bytes a voxel), beside the scan and the label volume",
                      0.01, 1e6},
        s.block_memory_gb);
  visit(ParameterSpec{"segmentation.parallel_blocks", "1",
                      "blocks whose watersheds run at once, one a core (1 = one after the "
                      "other); a scan that fits one block is split when each part owns at "
                      "least four overlaps of slices",
                      1, 64},
        s.parallel_blocks);
  visit(ParameterSpec{"segmentation.denoise_patch_radius_voxels", "voxel",
                      "non-local means patch radius (0 = no denoising)", 0, 10},
        s.denoise_patch_radius_voxels);
  visit(ParameterSpec{"segmentation.denoise_search_radius_voxels", "voxel",
                      "non-local means search radius", 1, 50},
        s.denoise_search_radius_voxels);
  visit(ParameterSpec{"segmentation.denoise_strength", "1",
                      "non-local means filtering strength h, in units of the noise's standard "
                      "deviation (estimated from the scan)",
                      0.05, 20},
        s.denoise_strength);
  auto& a = p.avatar;
  visit(ParameterSpec{"avatar.min_cells_per_radius", "1",
                      "level-set grid cells per grain radius, at least", 2, 100},
        a.min_cells_per_radius);
  visit(ParameterSpec{"avatar.surface_nodes", "1", "surface nodes per grain", 4, 1'000'000},
        a.surface_nodes);
  visit(ParameterSpec{"avatar.heaviside_width_cells", "cell",
                      "half-width of the smoothed Heaviside for mass properties", 0.05, 10},
        a.heaviside_width_cells);
  visit(ParameterSpec{"avatar.smoothing_voxels", "voxel",
                      "Gaussian sigma smoothing a grain's voxels before its surface is taken "
                      "(0 = none)",
                      0, 5},
        a.smoothing_voxels);
  visit(
      ParameterSpec{"avatar.max_initial_overlap_fraction", "1",
                    "initial overlap (fraction of radius) above which grains are contracted", 0, 1},
      a.max_initial_overlap_fraction);
  auto& r = p.removal;
  visit(ParameterSpec{"removal.grey_threshold", "grey",
                      "a grain is removed when its mean core grey falls below this", 0, 255},
        r.grey_threshold);
  visit(ParameterSpec{"removal.core_erosion_voxels", "voxel",
                      "erosion of the grain before averaging its grey value", 0, 20},
        r.core_erosion_voxels);
  visit(ParameterSpec{"removal.confirm_next_frame", "",
                      "require the next frame to confirm a removal"},
        r.confirm_next_frame);
  visit(ParameterSpec{"removal.frame_interval_minutes", "min",
                      "time between two frames of the series, for frame times", 0, inf},
        r.frame_interval_minutes);
  auto& t = p.tunnel;
  visit(ParameterSpec{"tunnel.samples", "1", "points along each spline, uniform in arc length", 2,
                      100'000},
        t.samples);
  visit(ParameterSpec{"tunnel.cross_section_half_width_mm", "mm",
                      "removed centroids this close to the section plane are projected", 0, inf},
        t.cross_section_half_width_mm);
  visit(ParameterSpec{"tunnel.surface_distance_mm", "mm",
                      "kept grains this close to removed ones are tunnel-surface grains", 0, inf},
        t.surface_distance_mm);
  visit(ParameterSpec{"tunnel.wall_margin_mm", "mm",
                      "the wall radius of a cross section lets removed grains this close inside "
                      "its wall, and kept ones this close outside it, still push it",
                      0, inf},
        t.wall_margin_mm);
  visit(ParameterSpec{"tunnel.kept_grain_weight", "1",
                      "how many grains each kept grain of the table stands for in the wall "
                      "radius (7 for a table that keeps one in seven); 0: estimated from the table",
                      0, inf},
        t.kept_grain_weight);
  visit(ParameterSpec{"tunnel.cluster_link_mm", "mm",
                      "removed grains of one frame closer than this belong to one cluster", 0, inf},
        t.cluster_link_mm);
  visit(ParameterSpec{"tunnel.track_link_mm", "mm",
                      "a frame's cluster this close to a tunnel's front continues that tunnel", 0,
                      inf},
        t.track_link_mm);
  visit(ParameterSpec{"tunnel.front_frames", "1",
                      "a tunnel's front is its grains of its last this many active frames "
                      "(0: all its grains)",
                      0, 1'000'000},
        t.front_frames);
  visit(ParameterSpec{"tunnel.min_branch_mm", "mm",
                      "a branch of a tunnel this long (below where it leaves another) is a "
                      "tunnel of its own",
                      0, inf},
        t.min_branch_mm);
  visit(ParameterSpec{"tunnel.min_climb_mm", "mm",
                      "a centreline that climbs again by this much after its lowest point is "
                      "two tunnels dug down from the surface whose bottoms met",
                      0, inf},
        t.min_climb_mm);
  visit(ParameterSpec{"tunnel.junction_look_mm", "mm",
                      "at a junction of a tunnel's tree, the arms' directions are taken over "
                      "this length of each (a centreline goes on along the straightest)",
                      1e-3, inf},
        t.junction_look_mm);
  visit(ParameterSpec{"tunnel.junction_max_turn_deg", "deg",
                      "a branch goes on across a centreline into an arm leaving it nearby "
                      "when that arm turns less than this from the branch (two tunnels that "
                      "cross)",
                      0, 180},
        t.junction_max_turn_deg);
  visit(ParameterSpec{"tunnel.knot_spacing_mm", "mm", "about one knot per this length of tunnel",
                      1e-3, inf},
        t.knot_spacing_mm);
  visit(
      ParameterSpec{"tunnel.min_grains", "1", "fewer removed grains do not make a tunnel", 1, 1e9},
      t.min_grains);
  visit(ParameterSpec{"tunnel.smoothing", "1",
                      "second-difference penalty of the centreline fit, relative to the data "
                      "(0 = plain least squares)",
                      0, 1e6},
        t.smoothing);
  visit(ParameterSpec{"tunnel.surface_layer_mm", "mm",
                      "removed grains this close below the sand surface are surface clearing, "
                      "not tunnels (0 = none)",
                      0, inf},
        t.surface_layer_mm);
  visit(
      ParameterSpec{"tunnel.straight_tolerance_mm", "mm",
                    "straight stretches keep every spline point within this of their line", 0, inf},
      t.straight_tolerance_mm);
  visit(ParameterSpec{"tunnel.min_straight_mm", "mm",
                      "straight stretches shorter than this merge into a neighbour", 0, inf},
        t.min_straight_mm);
  visit(ParameterSpec{"tunnel.wall_fit_tolerance_mm", "mm",
                      "the fitted centreline is refitted as straight pieces whose wall separates "
                      "removed from kept grains, cut where a simplification with this tolerance "
                      "cuts it (0 = not refitted)",
                      0, inf},
        t.wall_fit_tolerance_mm);
  visit(ParameterSpec{"tunnel.wall_fit_stiffness", "1",
                      "how firmly the straight pieces' corners stay where the first fit put "
                      "them, against the grains' push",
                      1e-6, inf},
        t.wall_fit_stiffness);
  visit(ParameterSpec{"tunnel.wall_fit_knot_spacing_mm", "mm",
                      "about one knot per this length of a refitted centreline", 1e-3, inf},
        t.wall_fit_knot_spacing_mm);
  auto& d = p.dem;
  visit(ParameterSpec{"dem.density", "kg/m^3", "grain density (any solid: 100 to 25,000)", 100,
                      25'000},
        d.density);
  visit(ParameterSpec{"dem.normal_stiffness", "N/m", "normal stiffness kn per node", 1e-3, 1e9},
        d.normal_stiffness);
  visit(ParameterSpec{"dem.shear_to_normal_stiffness", "1", "ks / kn", 0, 10},
        d.shear_to_normal_stiffness);
  visit(ParameterSpec{"dem.friction", "1", "Coulomb friction coefficient", 0, 10}, d.friction);
  visit(
      ParameterSpec{"dem.global_damping", "1/s", "global (velocity-proportional) damping", 0, 1e6},
      d.global_damping);
  visit(ParameterSpec{"dem.restitution", "1",
                      "coefficient of restitution of a contact, whatever its node count", 0.01, 1},
        d.restitution);
  visit(ParameterSpec{"dem.time_step_factor", "1", "dt = factor * sqrt(m_min / kn)", 1e-6, 1},
        d.time_step_factor);
  visit(ParameterSpec{"dem.time_step", "s",
                      "explicit time step (0: from dem.time_step_factor); refused above the "
                      "step stable for dem.stable_contact_nodes",
                      0, inf},
        d.time_step);
  visit(ParameterSpec{"dem.gravity", "m/s^2",
                      "gravitational acceleration along -z (at most 100 g, a centrifuge)", 0, 1000},
        d.gravity);
  visit(ParameterSpec{"dem.kinetic_energy_threshold_kg_vox2_per_s2", "kg*voxel^2/s^2",
                      "equilibrium kinetic energy threshold (the paper's units)", 0, inf},
        d.kinetic_energy_threshold_kg_vox2_per_s2);
  visit(ParameterSpec{"dem.unbalanced_force_tolerance", "1",
                      "equilibrium tolerance on the largest unbalanced force ratio", 0, inf},
        d.unbalanced_force_tolerance);
  visit(ParameterSpec{"dem.force_balance_criterion", "",
                      "equilibrium also needs the unbalanced force ratio below "
                      "dem.unbalanced_force_tolerance (always under FIRE; false: the paper's "
                      "kinetic-energy criterion alone, met at the first check after a removal)"},
        d.force_balance_criterion);
  visit(ParameterSpec{"dem.max_contact_nodes", "1",
                      "Caltech cap on nodes in contact per pair (0 = off)", 0, inf},
        d.max_contact_nodes);
  visit(ParameterSpec{"dem.stable_contact_nodes", "1",
                      "touching nodes of the largest flat contact the time step must integrate "
                      "stably with its dashpot (a larger step is refused)",
                      1, 1'000'000},
        d.stable_contact_nodes);
  visit(ParameterSpec{"dem.both_way_contacts", "",
                      "test each grain's nodes in the other's level set, halving the springs "
                      "(false: the smaller grain's nodes only)"},
        d.both_way_contacts);
  visit(ParameterSpec{"dem.max_overlap_fraction", "1",
                      "a run stops when an overlap exceeds this fraction of the smallest grain "
                      "radius",
                      1e-6, 2},
        d.max_overlap_fraction);
  visit(ParameterSpec{"dem.max_steps_per_frame", "1",
                      "give up on equilibrium after this many steps", 1, inf},
        d.max_steps_per_frame);
  visit(ParameterSpec{"dem.sleep_velocity", "m/s",
                      "grains slower than this, nearly balanced for dem.sleep_steps steps, "
                      "sleep until their forces change (0 = never)",
                      0, inf},
        d.sleep_velocity);
  visit(ParameterSpec{"dem.sleep_steps", "1", "calm steps before a grain sleeps", 1, inf},
        d.sleep_steps);
  visit(ParameterSpec{"dem.fire_relaxation", "",
                      "simulate finds each frame's equilibrium by FIRE relaxation (false: the "
                      "paper's damped dynamics throughout)"},
        d.fire_relaxation);
  auto& b = p.bonds;
  visit(ParameterSpec{"bonds.enabled", "", "moisture cohesion by parallel bonds"}, b.enabled);
  visit(ParameterSpec{"bonds.surface_tension", "N/m", "surface tension of the pore water", 0, inf},
        b.surface_tension);
  visit(ParameterSpec{"bonds.water_content", "1", "gravimetric water content", 0, 1},
        b.water_content);
  visit(ParameterSpec{"bonds.specific_gravity", "1", "specific gravity of the grains", 1e-6, inf},
        b.specific_gravity);
  visit(ParameterSpec{"bonds.grain_diameter_mm", "mm", "grain diameter in the capillary formula",
                      1e-9, inf},
        b.grain_diameter_mm);
  visit(ParameterSpec{"bonds.normal_strength_factor", "1", "Cn = factor * C", 0, inf},
        b.normal_strength_factor);
  visit(ParameterSpec{"bonds.shear_to_normal_strength", "1", "Cs / Cn", 0, inf},
        b.shear_to_normal_strength);
  visit(ParameterSpec{"bonds.area_mm2", "mm^2", "bond cross-section area A", 1e-12, inf},
        b.area_mm2);
  visit(ParameterSpec{"bonds.stiffness_factor", "1",
                      "bond normal stiffness kn*A = factor * C / (reference voxel)", 0, inf},
        b.stiffness_factor);
  visit(ParameterSpec{"bonds.shear_to_normal_stiffness", "1", "bond ks / kn", 0, inf},
        b.shear_to_normal_stiffness);
  visit(ParameterSpec{"bonds.gap_mm", "mm", "bonds form between grains closer than this", 0, inf},
        b.gap_mm);
  visit(ParameterSpec{"bonds.creation_interval_steps", "1", "steps between bond creation passes", 1,
                      inf},
        b.creation_interval_steps);
}

/// Capillary bond strength C = (π/2) σ d [2 − ((8/9) ω Gs)^(1/4)] in newtons (SI eq. of
/// the paper; 0.378 mN with the defaults).
[[nodiscard]] double capillary_bond_strength(const BondParameters& bonds);

}  // namespace burrow
