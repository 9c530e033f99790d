#include "burrow/dem/simulate_stage.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <optional>
#include <sstream>
#include <unordered_map>

#include <tbb/task_arena.h>

#include "binary_stream.h"
#include "burrow/avatar/contraction.h"
#include "burrow/dem/simulation.h"
#include "burrow/error.h"
#include "burrow/io/atomic_file.h"
#include "burrow/io/file_guard.h"
#include "burrow/params/parameters_io.h"
#include "burrow/version.h"

namespace burrow::dem {

using namespace detail;

SleepLaw sleep_law(const DemParameters& dem) {
  SleepLaw law;
  law.velocity = dem.sleep_velocity;
  law.calm_steps = dem.sleep_steps;
  law.sleep_ratio = 0.25 * dem.unbalanced_force_tolerance;
  law.wake_ratio = 0.5 * dem.unbalanced_force_tolerance;
  return law;
}

ContactLaw contact_law(const DemParameters& dem) {
  ContactLaw law;
  law.normal_stiffness = dem.normal_stiffness;
  law.shear_stiffness = dem.normal_stiffness * dem.shear_to_normal_stiffness;
  law.friction = dem.friction;
  law.restitution = dem.restitution;
  law.max_contact_nodes = dem.max_contact_nodes;
  law.stable_contact_nodes = dem.stable_contact_nodes;
  law.both_ways = dem.both_way_contacts;
  return law;
}

ProjectModel make_project_model(const Project& project, const Parameters& parameters) {
  if (project.avatars.size() == 0)
    throw ParameterError("simulate: project '" + project.name +
                         "' has no avatars; expected a segmented project with level sets "
                         "(burrow-cli segment, or import of LS-DEM morphologies)");
  if (!project.container.defined())
    throw ParameterError("simulate: project '" + project.name +
                         "' has no container; expected the frustum (segment --container)");
  ProjectModel out;
  out.length_unit = project.scans.empty() ? 0 : project.scans.front().volume.spacing[0];
  if (!(out.length_unit > 0))
    throw ParameterError("simulate: project '" + project.name +
                         "' has no reference scan voxel size; the paper's kinetic-energy and "
                         "bond-stiffness constants are in voxel units");
  const DemParameters& d = parameters.dem;
  const BondParameters& b = parameters.bonds;

  // Shapes: a copy of the avatars, contracted where they overlap a neighbour too much.
  auto shapes = std::make_shared<AvatarSet>(project.avatars);
  const avatar::ContractionResult contraction = avatar::contract_overlapping(
      *shapes, project.contacts, parameters.avatar.max_initial_overlap_fraction);
  out.contracted = contraction.contracted.size();
  out.worst_overlap_before = contraction.worst_overlap_before;
  out.worst_overlap_after = contraction.worst_overlap_after;

  std::unordered_map<std::uint32_t, std::uint32_t> avatar_of_id;
  for (std::size_t a = 0; a < shapes->size(); ++a)
    avatar_of_id.emplace(shapes->grain_id[a], static_cast<std::uint32_t>(a));
  DemModel& model = out.model;
  model.shapes = shapes;
  out.body_of_row.assign(project.grains.size(), UINT32_MAX);
  std::vector<std::uint32_t> avatar_of_body;
  for (std::size_t row = 0; row < project.grains.size(); ++row) {
    if (project.grains.flags[row] & grain_non_physical) {
      ++out.dropped_non_physical;
      continue;
    }
    const auto it = avatar_of_id.find(project.grains.id[row]);
    if (it == avatar_of_id.end()) {
      ++out.without_avatar;
      continue;
    }
    out.body_of_row[row] = static_cast<std::uint32_t>(model.size());
    model.add_body(it->second, static_cast<std::uint32_t>(row));
    avatar_of_body.push_back(it->second);
  }
  if (model.size() == 0)
    throw ParameterError("simulate: none of the " + std::to_string(project.grains.size()) +
                         " grains of '" + project.name +
                         "' can be simulated (no avatars or all "
                         "flagged non-physical)");

  model.contact = contact_law(d);
  model.gravity = {0, 0, -d.gravity};
  model.global_damping = d.global_damping;
  model.sleep = sleep_law(d);
  model.fire.enabled = d.fire_relaxation;

  const double strength = capillary_bond_strength(b);
  model.bonds.enabled = b.enabled;
  model.bonds.area = b.area_mm2 * 1e-6;
  model.bonds.normal_strength = b.normal_strength_factor * strength;
  model.bonds.shear_strength = b.shear_to_normal_strength * model.bonds.normal_strength;
  model.bonds.normal_stiffness = b.stiffness_factor * strength / out.length_unit;
  model.bonds.shear_stiffness = b.shear_to_normal_stiffness * model.bonds.normal_stiffness;
  model.bonds.gap = b.gap_mm * 1e-3;
  model.bonds.creation_interval_steps = b.creation_interval_steps;

  const Container& c = project.container;
  model.walls = {plane_wall(c.axis_center, {0, 0, 1}),
                 frustum_side_wall(c.axis_center, c.bottom_radius, c.top_radius, c.height)};

  double min_radius = std::numeric_limits<double>::infinity();
  for (double r : model.bounding_radius)
    min_radius = std::min(min_radius, r);
  model.verlet_skin = std::max(0.2 * min_radius, b.enabled ? 1.05 * model.bonds.gap : 0.0);
  model.node_skin = node_skin_per_radius * min_radius;
  model.time_step =
      d.time_step > 0 ? d.time_step : d.time_step_factor * model.stability_time_step();
  model.validate();

  out.state.resize(model.size());
  for (std::size_t body = 0; body < model.size(); ++body) {
    out.state.position[body] = shapes->center_of_mass[avatar_of_body[body]];
    out.state.orientation[body] = shapes->orientation[avatar_of_body[body]];
  }
  out.kinetic_energy_threshold =
      d.kinetic_energy_threshold_kg_vox2_per_s2 * out.length_unit * out.length_unit;
  return out;
}

namespace {

// A checkpoint is a small file with where the run stands and the engine's state, rewritten
// as the run goes, and one file per finished frame beside it, written once: a checkpoint
// then costs the engine's state, not every frame finished so far (52 frames of 60,000
// grains would be ~1.5 GB to rewrite each time).
constexpr char checkpoint_magic[] = "BURROWSIM";
constexpr char frame_file_magic[] = "BURROWSIMFRAME";
constexpr std::uint32_t checkpoint_version = 4;
/// Consecutive checks (of `SimulateOptions::check_interval_steps` each) without a tenth's
/// progress of the windowed ratio, each finding FIRE's step below
/// `fire_stall_step_fraction` of the model's, after which a frame's FIRE relaxation hands
/// over to the damped dynamics.
constexpr std::int64_t fire_stall_checks = 20;
/// FIRE halves its step whenever the power turns negative and regrows it by a tenth a
/// step: held below a quarter, the power turns at nearly every step — a chatter, not the
/// slow but real settling of a grain that swings on a bond or falls into the tunnel, which
/// FIRE finishes sooner than the damped dynamics would.
constexpr double fire_stall_step_fraction = 0.25;
/// A grain started from rest under gravity and the global damping α never moves faster
/// than the terminal speed g/α, nor than a free fall over the packing's height. One that
/// moves this many times faster (nine times the kinetic energy) took its energy from a
/// contact or a bond: an unstable contact, or grains pushed into each other.
constexpr double energy_jump_speed_factor = 3;

/// One check of a FIRE relaxation for a stall (`fire_stall_checks` above): whether it has
/// stalled, given the check's windowed unbalanced ratio and FIRE's step, updating the best
/// ratio seen and the count of checks without progress (kept in checkpoints).
bool fire_stalled(double ratio, double fire_step, double model_step, double& best_ratio,
                  std::int64_t& checks_without_progress) {
  if (ratio < 0.9 * best_ratio) {
    best_ratio = ratio;
    checks_without_progress = 0;
  } else if (fire_step >= fire_stall_step_fraction * model_step) {
    checks_without_progress = 0;
  } else if (++checks_without_progress >= fire_stall_checks) {
    return true;
  }
  return false;
}

/// The fastest speed gravity can give a grain from rest (m/s): above.
double gravity_speed_bound(const DemModel& model, double packing_height, bool relaxing) {
  const double g =
      std::sqrt(model.gravity[0] * model.gravity[0] + model.gravity[1] * model.gravity[1] +
                model.gravity[2] * model.gravity[2]);
  const double fall = std::sqrt(2 * g * packing_height);
  // FIRE runs undamped (Simulation: relaxing).
  return !relaxing && model.global_damping > 0 ? std::min(fall, g / model.global_damping) : fall;
}

/// The height a grain could fall in the packing: its centres' height range and a grain
/// diameter at each end.
double packing_height(const DemModel& model, const DemState& state) {
  double low = std::numeric_limits<double>::infinity(), high = -low, radius = 0;
  for (std::size_t i = 0; i < state.size(); ++i) {
    if (!state.alive[i])
      continue;
    low = std::min(low, state.position[i][2]);
    high = std::max(high, state.position[i][2]);
    radius = std::max(radius, model.bounding_radius[i]);
  }
  return high >= low ? high - low + 4 * radius : 0;
}

struct FastestBody {
  std::uint32_t body = StepStatistics::no_body;
  double speed = 0;  ///< m/s
};

FastestBody fastest_body(const DemState& state) {
  FastestBody out;
  for (std::size_t i = 0; i < state.size(); ++i) {
    if (!state.alive[i])
      continue;
    const Vec3& v = state.velocity[i];
    const double speed = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (speed > out.speed)
      out = {static_cast<std::uint32_t>(i), speed};
  }
  return out;
}

std::uint64_t fnv1a(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char ch : text)
    h = (h ^ ch) * 1099511628211ull;
  return h;
}

/// Identifies the run a checkpoint belongs to: the grains, the frames and the parameters.
std::uint64_t run_fingerprint(const Project& project, const Parameters& parameters,
                              const ProjectModel& pm, const std::vector<std::int32_t>& frames) {
  std::ostringstream s;
  s << parameters_to_toml(parameters) << '|' << pm.model.size() << '|' << project.grains.size();
  for (std::int32_t f : frames)
    s << ',' << f;
  for (std::size_t r = 0; r < project.excavation.removal_frame.size(); ++r)
    s << ';' << project.excavation.removal_frame[r];
  for (const Vec3& x : pm.state.position)
    s << '/' << x[0] << ',' << x[1] << ',' << x[2];
  return fnv1a(s.str());
}

void write_frame(Writer& w, const SimulationFrame& f) {
  w.value(f.frame_index);
  w.vector(f.grain_rows);
  w.vector(f.position);
  w.vector(f.orientation);
  w.vector(f.velocity);
  w.vector(f.angular_velocity);
  w.vector(f.contacts);
  w.vector(f.bonds);
  w.value(f.kinetic_energy);
  w.value(f.unbalanced_force_ratio);
  w.value(f.steps);
  w.value(f.time_step);
}

SimulationFrame read_frame(Reader& r) {
  constexpr std::uint64_t limit = std::uint64_t{1} << 34;
  SimulationFrame f;
  f.frame_index = r.value<std::int32_t>();
  f.grain_rows = r.vector<std::uint32_t>(limit);
  f.position = r.vector<Vec3>(limit);
  f.orientation = r.vector<Quat>(limit);
  f.velocity = r.vector<Vec3>(limit);
  f.angular_velocity = r.vector<Vec3>(limit);
  f.contacts = r.vector<ContactRecord>(limit);
  f.bonds = r.vector<BondRecord>(limit);
  f.kinetic_energy = r.value<double>();
  f.unbalanced_force_ratio = r.value<double>();
  f.steps = r.value<std::int64_t>();
  f.time_step = r.value<double>();
  return f;
}

/// Where a run stands: which frame it is in, and what it has finished.
struct RunPosition {
  std::size_t frame_cursor = 0;     ///< index into the frame list of the frame being run
  bool removal_done = false;        ///< the current frame's grains have been deleted
  std::uint64_t frame_removed = 0;  ///< how many that was
  std::int64_t frame_steps = 0;     ///< steps taken in the current frame
  /// FIRE's progress in the current frame: the best windowed ratio so far, and the checks
  /// since it last fell by a tenth.
  double best_ratio = std::numeric_limits<double>::infinity();
  std::int64_t checks_without_progress = 0;
  std::size_t largest_contact_nodes = 0;  ///< in the current frame, so far
  double contact_step_ratio = 0;          ///< in the current frame, so far
  /// The relaxed start (relax_before_bonds): its steps, the deepest overlap it left (m),
  /// whether it came to rest, and the bonds made at its end (counted after frame 0's
  /// first step).
  std::int64_t relaxation_steps = 0;
  double relaxed_overlap = 0;
  bool relaxation_converged = true;
  std::uint64_t bonds_created = 0;
  std::vector<SimulationFrame> frames;
  std::vector<SimulatedFrame> report;
};

void write_or_throw(const std::filesystem::path& path,
                    const std::function<void(std::ostream&)>& body) {
  io::remove_stale_temporaries(path);
  io::AtomicReplacement replacement(path);
  {
    std::ofstream out(replacement.temporary(), std::ios::binary);
    if (!out)
      throw FileError("simulate: cannot write the checkpoint " + path.string());
    body(out);
    out.flush();
    if (!out)
      throw FileError("simulate: could not write the checkpoint " + path.string() +
                      " (disk full?)");
  }
  replacement.commit();
}

/// Finished frame `cursor` (its record and summary), in its own file.
void save_frame_file(const std::filesystem::path& checkpoint, std::uint64_t fingerprint,
                     std::size_t cursor, const SimulationFrame& frame,
                     const SimulatedFrame& summary) {
  write_or_throw(checkpoint_frame_path(checkpoint, cursor), [&](std::ostream& out) {
    Writer w(out);
    out.write(frame_file_magic, sizeof frame_file_magic);
    w.value(checkpoint_version);
    w.value(fingerprint);
    w.value(static_cast<std::uint64_t>(cursor));
    write_frame(w, frame);
    w.value(summary);
  });
}

void read_frame_file(const std::filesystem::path& checkpoint, std::uint64_t fingerprint,
                     std::size_t cursor, RunPosition& run) {
  const std::filesystem::path path = checkpoint_frame_path(checkpoint, cursor);
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw FileError("simulate: " + path.string() + ", frame " + std::to_string(cursor) +
                    " of the checkpoint " + checkpoint.string() +
                    ", is missing; delete the checkpoint to start afresh");
  char head[sizeof frame_file_magic]{};
  in.read(head, sizeof head);
  Reader r(in);
  try {  // a file cut short anywhere, its header included, is named
    if (!in || std::memcmp(head, frame_file_magic, sizeof frame_file_magic) != 0 ||
        r.value<std::uint32_t>() != checkpoint_version || r.value<std::uint64_t>() != fingerprint ||
        r.value<std::uint64_t>() != cursor)
      throw FileError("simulate: " + path.string() + " is not frame " + std::to_string(cursor) +
                      " of the checkpoint " + checkpoint.string() +
                      "; delete the checkpoint to start afresh");
    run.frames.push_back(read_frame(r));
    run.report.push_back(r.value<SimulatedFrame>());
  } catch (const FileError& e) {
    if (std::string(e.what()).rfind("simulate: ", 0) == 0)
      throw;
    throw FileError("simulate: " + path.string() + ": " + e.what());
  }
}

void save_checkpoint(const std::filesystem::path& path, std::uint64_t fingerprint,
                     const RunPosition& run, const Simulation& sim) {
  write_or_throw(path, [&](std::ostream& out) {
    Writer w(out);
    out.write(checkpoint_magic, sizeof checkpoint_magic);
    w.value(checkpoint_version);
    w.value(fingerprint);
    w.value(static_cast<std::uint64_t>(run.frame_cursor));
    w.value(static_cast<std::uint8_t>(run.removal_done));
    w.value(run.frame_removed);
    w.value(run.frame_steps);
    w.value(run.best_ratio);
    w.value(run.checks_without_progress);
    w.value(static_cast<std::uint64_t>(run.largest_contact_nodes));
    w.value(run.contact_step_ratio);
    w.value(run.relaxation_steps);
    w.value(run.relaxed_overlap);
    w.value(static_cast<std::uint8_t>(run.relaxation_converged));
    w.value(run.bonds_created);
    w.value(static_cast<std::uint64_t>(run.frames.size()));
    sim.save(out);
  });
}

SimulateResult run_in_arena(const Project& project, const Parameters& parameters,
                            const SimulateOptions& options, Progress progress);

std::string grain_name(const Project& project, const DemModel& model, std::uint32_t body) {
  const std::uint32_t row = model.grain_row[body];
  return "grain " + std::to_string(project.grains.id[row]);
}

/// The other side of the deepest overlap of the window: a grain, or the container's wall.
std::string deepest_overlap_partner(const Project& project, const DemModel& model,
                                    const StepStatistics& s) {
  return s.deepest_overlap_second == StepStatistics::no_body
             ? "a container wall"
             : grain_name(project, model, s.deepest_overlap_second);
}

/// Stops a run whose state went bad, before anything of it is checkpointed: a state that
/// is no longer finite, or two bodies sunk into each other deeper than `max_overlap`.
void check_health(const Project& project, const Simulation& sim, std::int32_t frame,
                  std::int64_t frame_step, double max_overlap) {
  const StepStatistics& s = sim.statistics();
  const DemModel& model = sim.model();
  const std::string where =
      "simulate: frame " + std::to_string(frame) + ", step " + std::to_string(frame_step) + ": ";
  if (s.non_finite_body != StepStatistics::no_body)
    throw NumericalError(where + grain_name(project, model, s.non_finite_body) +
                         " has a position or velocity that is not a finite number; suspect "
                         "dem.gravity, dem.time_step or dem.time_step_factor, or the grain's "
                         "mass and centroid in the project (the last checkpoint is kept)");
  if (s.window_deepest_overlap > max_overlap) {
    char depth[96];
    std::snprintf(depth, sizeof depth, " overlap by %.4g mm (the limit is %.4g mm, ",
                  s.window_deepest_overlap * 1e3, max_overlap * 1e3);
    const std::string other = deepest_overlap_partner(project, model, s);
    throw NumericalError(where + grain_name(project, model, s.deepest_overlap_first) + " and " +
                         other + depth +
                         "dem.max_overlap_fraction of the smallest grain radius); suspect two "
                         "grains at the same place in the project (a duplicated grain), a step "
                         "too large for the stiffness, or dem.gravity (the last checkpoint is "
                         "kept)");
  }
}

/// Whether a frame's equilibrium needs the force balance beside the kinetic energy: when
/// asked, and always under FIRE, which stops every body whenever the power turns.
bool needs_force_balance(const Parameters& parameters) {
  return parameters.dem.force_balance_criterion || parameters.dem.fire_relaxation;
}

struct RelaxedStart {
  std::int64_t steps = 0;
  double initial_overlap = 0, deepest_overlap = 0;  ///< m
  bool converged = false;
};

/// The relaxed start (docs/algorithms.md "The relaxed start"): the segmented packing is
/// not at rest in the model — its overlaps push grains apart and gravity settles them —
/// and bonds formed on its geometry would be loaded, and broken, by that motion in a way
/// that depends on the method. So frame 0 is first brought to rest without bonds, by the
/// frame's own method (the damped dynamics or FIRE),
/// until the kinetic energy and unbalanced force criteria hold and no overlap is deeper
/// than a micrometre (an overlap under gravity is ~0.1 µm). The rest state replaces
/// `pm.state`, at rest: the bonds form on it at the first step.
RelaxedStart relax_before_bonds(const Project& project, ProjectModel& pm,
                                const Parameters& parameters, const SimulateOptions& options,
                                double max_overlap, Progress& progress) {
  constexpr double settled_overlap = 1e-6;  // m
  DemModel unbonded = pm.model;
  unbonded.bonds.enabled = false;
  Simulation sim(unbonded, pm.state);
  if (unbonded.fire.enabled)
    sim.set_fire_active(true);
  RelaxedStart out;
  double best_ratio = std::numeric_limits<double>::infinity();
  std::int64_t checks_without_progress = 0;
  const std::int64_t max_steps = parameters.dem.max_steps_per_frame;
  const std::int64_t chunk = std::max<std::int64_t>(1, options.check_interval_steps);
  auto last_snapshot = std::chrono::steady_clock::now();
  while (out.steps < max_steps) {
    const std::int64_t n = std::min(chunk, max_steps - out.steps);
    sim.step(n);
    if (out.steps == 0)
      out.initial_overlap = sim.statistics().deepest_overlap;
    out.steps += n;
    check_health(project, sim, 0, out.steps, max_overlap);
    const double ratio = sim.statistics().window_unbalanced_force_ratio;
    sim.restart_force_window();
    const double ke = sim.energies().kinetic();
    out.deepest_overlap = sim.statistics().deepest_overlap;
    out.converged =
        ke < pm.kinetic_energy_threshold &&
        (!needs_force_balance(parameters) || ratio < parameters.dem.unbalanced_force_tolerance) &&
        out.deepest_overlap < settled_overlap;
    char detail[160];
    std::snprintf(detail, sizeof detail, "step %lld, KE %.3g J, unbalanced %.3g, overlap %.3g um",
                  static_cast<long long>(out.steps), ke, ratio, out.deepest_overlap * 1e6);
    progress.update(std::min(0.99, static_cast<double>(out.steps) / static_cast<double>(max_steps)),
                    detail);
    if (options.on_snapshot &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - last_snapshot).count() >=
            options.snapshot_interval_s) {
      SimulationFrame snapshot = sim.frame(0);
      snapshot.steps = out.steps;
      options.on_snapshot(std::move(snapshot));
      last_snapshot = std::chrono::steady_clock::now();
    }
    if (out.converged)
      break;
    // The same hand-over as in the frames (run_in_arena): a FIRE that chatters at its
    // smallest step would spend the whole budget here.
    if (sim.fire_active() && fire_stalled(ratio, sim.step_size(), unbonded.time_step, best_ratio,
                                          checks_without_progress)) {
      sim.set_fire_active(false);
      char line[160];
      std::snprintf(line, sizeof line,
                    "frame 0: FIRE stalled at unbalanced %.3g after %lld steps of the relaxed "
                    "start; the damped dynamics go on",
                    ratio, static_cast<long long>(out.steps));
      progress.message(line);
    }
    progress.check_cancelled();
  }
  DemState rest = sim.state();
  std::fill(rest.velocity.begin(), rest.velocity.end(), Vec3{0, 0, 0});
  std::fill(rest.angular_velocity.begin(), rest.angular_velocity.end(), Vec3{0, 0, 0});
  std::fill(rest.sleep.begin(), rest.sleep.end(), std::uint8_t{0});
  std::fill(rest.calm_steps.begin(), rest.calm_steps.end(), 0u);
  rest.synchronised = true;
  rest.step = 0;
  rest.time = 0;
  pm.state = std::move(rest);
  return out;
}

}  // namespace

SimulateResult run_simulate_stage(const Project& project, const Parameters& parameters,
                                  const SimulateOptions& options, Progress progress) {
  if (options.threads < 0)
    throw ParameterError("simulate: --threads " + std::to_string(options.threads) +
                         "; expected a positive count (or 0 for every core)");
  tbb::task_arena arena(options.threads > 0 ? options.threads : tbb::task_arena::automatic);
  return arena.execute([&] { return run_in_arena(project, parameters, options, progress); });
}

namespace {

SimulateResult run_in_arena(const Project& project, const Parameters& parameters,
                            const SimulateOptions& options, Progress progress) {
  validate(parameters);
  progress.begin_step("building the simulation");
  ProjectModel pm = make_project_model(project, parameters);

  // Frame 0 is the reference packing; then every frame of the excavation in time order.
  std::vector<std::int32_t> all_frames{0};
  for (std::int32_t f : project.excavation.frame_indices)
    if (f > 0)
      all_frames.push_back(f);
  std::sort(all_frames.begin(), all_frames.end());
  all_frames.erase(std::unique(all_frames.begin(), all_frames.end()), all_frames.end());
  const std::int32_t last = options.last_frame < 0 ? all_frames.back() : options.last_frame;
  if (options.first_frame < 0 || options.first_frame > last || last > all_frames.back())
    throw ParameterError("simulate: --frames " + std::to_string(options.first_frame) + ":" +
                         std::to_string(last) +
                         "; expected A:B within 0:" + std::to_string(all_frames.back()));
  std::vector<std::int32_t> frames;
  for (std::int32_t f : all_frames)
    if (f <= last)
      frames.push_back(f);  // earlier frames are run too: their removals matter

  const std::uint64_t fingerprint = run_fingerprint(project, parameters, pm, frames);
  std::optional<Simulation> resumed;  // from the checkpoint, when there is one
  RunPosition run;
  SimulateResult result;
  if (!options.checkpoint.empty() && std::filesystem::exists(options.checkpoint)) {
    std::ifstream in(options.checkpoint, std::ios::binary);
    char head[sizeof checkpoint_magic]{};
    in.read(head, sizeof head);
    if (!in || std::memcmp(head, checkpoint_magic, sizeof checkpoint_magic) != 0)
      throw FileError("simulate: " + options.checkpoint.string() +
                      " is not a Burrow simulation checkpoint; delete it or choose another path");
    Reader r(in);
    if (const auto version = r.value<std::uint32_t>(); version != checkpoint_version)
      throw FileError("simulate: the checkpoint " + options.checkpoint.string() + " is of format " +
                      std::to_string(version) + " (this Burrow writes " +
                      std::to_string(checkpoint_version) + "); delete it to start afresh");
    if (r.value<std::uint64_t>() != fingerprint)
      throw FileError("simulate: the checkpoint " + options.checkpoint.string() +
                      " belongs to another run (other grains, frames or parameters); delete it "
                      "to start afresh");
    run.frame_cursor = r.value<std::uint64_t>();
    run.removal_done = r.value<std::uint8_t>() != 0;
    run.frame_removed = r.value<std::uint64_t>();
    run.frame_steps = r.value<std::int64_t>();
    run.best_ratio = r.value<double>();
    run.checks_without_progress = r.value<std::int64_t>();
    run.largest_contact_nodes = r.value<std::uint64_t>();
    run.contact_step_ratio = r.value<double>();
    run.relaxation_steps = r.value<std::int64_t>();
    run.relaxed_overlap = r.value<double>();
    run.relaxation_converged = r.value<std::uint8_t>() != 0;
    run.bonds_created = r.value<std::uint64_t>();
    const auto done = r.value<std::uint64_t>();
    if (done > frames.size() || run.frame_cursor > frames.size() || done != run.frame_cursor)
      throw FileError("simulate: the checkpoint " + options.checkpoint.string() + " is corrupt");
    for (std::uint64_t k = 0; k < done; ++k)
      read_frame_file(options.checkpoint, fingerprint, k, run);
    try {
      resumed.emplace(Simulation::load(pm.model, in));
    } catch (const FileError& e) {
      throw FileError("simulate: " + options.checkpoint.string() + ": " + e.what());
    }
    result.resumed = true;
    progress.message("resuming from " + options.checkpoint.string() + " in frame " +
                     std::to_string(frames[std::min(run.frame_cursor, frames.size() - 1)]));
  }

  const std::int64_t max_steps = parameters.dem.max_steps_per_frame;
  double smallest_radius = std::numeric_limits<double>::infinity();
  for (double r : pm.model.bounding_radius)
    smallest_radius = std::min(smallest_radius, r);
  const double max_overlap = parameters.dem.max_overlap_fraction * smallest_radius;
  if (!resumed && pm.model.bonds.enabled) {
    progress.begin_step("relaxing the packing before its bonds form");
    const RelaxedStart relaxed =
        relax_before_bonds(project, pm, parameters, options, max_overlap, progress);
    run.relaxation_steps = relaxed.steps;
    run.relaxed_overlap = relaxed.deepest_overlap;
    run.relaxation_converged = relaxed.converged;
    char line[200];
    std::snprintf(line, sizeof line,
                  "frame 0: the packing relaxed without bonds in %lld steps, the deepest overlap "
                  "%.3g um (from %.3g um)%s",
                  static_cast<long long>(relaxed.steps), relaxed.deepest_overlap * 1e6,
                  relaxed.initial_overlap * 1e6, relaxed.converged ? "" : ", not at rest");
    progress.message(line);
  }
  Simulation sim = resumed ? std::move(*resumed) : Simulation(pm.model, pm.state);
  const double height = packing_height(pm.model, sim.state());
  const auto started = std::chrono::steady_clock::now();
  auto last_checkpoint = started;
  const std::int64_t chunk = std::max<std::int64_t>(1, options.check_interval_steps);
  const auto checkpoint_now = [&] {
    if (!options.checkpoint.empty())
      save_checkpoint(options.checkpoint, fingerprint, run, sim);
    last_checkpoint = std::chrono::steady_clock::now();
  };
  std::int64_t steps_this_call = 0;
  auto last_snapshot = std::chrono::steady_clock::now();
  progress.begin_step("simulating the excavation");
  while (run.frame_cursor < frames.size()) {
    const std::int32_t frame = frames[run.frame_cursor];
    const auto frame_started = std::chrono::steady_clock::now();
    if (!run.removal_done) {
      std::vector<std::uint32_t> gone;
      for (std::size_t row = 0; row < project.excavation.removal_frame.size(); ++row) {
        const std::int32_t when = project.excavation.removal_frame[row];
        const std::int32_t previous = run.frame_cursor == 0 ? 0 : frames[run.frame_cursor - 1];
        if (when != Excavation::never_removed && when > previous && when <= frame &&
            row < pm.body_of_row.size() && pm.body_of_row[row] != UINT32_MAX)
          gone.push_back(pm.body_of_row[row]);
      }
      run.frame_removed = gone.size();
      if (!gone.empty())
        sim.remove_bodies(gone);
      if (pm.model.fire.enabled)
        sim.set_fire_active(true);
      run.removal_done = true;
      run.frame_steps = 0;
      run.best_ratio = std::numeric_limits<double>::infinity();
      run.checks_without_progress = 0;
      run.largest_contact_nodes = 0;
      run.contact_step_ratio = 0;
    }
    bool converged = false;
    bool warned_step = false, warned_energy = false, warned_overlap = false;
    double window_ratio = sim.statistics().window_unbalanced_force_ratio;
    while (run.frame_steps < max_steps) {
      const std::int64_t n = std::min(chunk, max_steps - run.frame_steps);
      sim.step(n);
      if (run.frame_cursor == 0 && run.frame_steps == 0)
        run.bonds_created = sim.statistics().intact_bonds + sim.statistics().broken_bonds;
      run.frame_steps += n;
      steps_this_call += n;
      check_health(project, sim, frame, run.frame_steps, max_overlap);
      run.largest_contact_nodes =
          std::max(run.largest_contact_nodes, sim.statistics().largest_contact_nodes);
      run.contact_step_ratio =
          std::max(run.contact_step_ratio, sim.statistics().contact_step_ratio);
      if (sim.statistics().contact_step_ratio > 1 && !warned_step) {
        warned_step = true;
        char line[320];
        std::snprintf(line, sizeof line,
                      "warning: frame %d, step %lld: a contact of %zu touching nodes is %.2f "
                      "times past the stable step with its dashpot; set "
                      "dem.stable_contact_nodes to at least that count (it then asks for a "
                      "smaller dem.time_step_factor)",
                      frame, static_cast<long long>(run.frame_steps),
                      sim.statistics().largest_contact_nodes, sim.statistics().contact_step_ratio);
        progress.message(line);
      }
      // Deeper than a tenth of the limit that stops the run (check_health): at rest under
      // gravity a node sinks a fraction of a micrometre, so this is a grain pushed into
      // another, and its forces are far from the grains' weights.
      if (!warned_overlap && sim.statistics().window_deepest_overlap > 0.1 * max_overlap) {
        warned_overlap = true;
        const StepStatistics& st = sim.statistics();
        const std::string other = deepest_overlap_partner(project, pm.model, st);
        char line[400];
        std::snprintf(line, sizeof line,
                      "warning: frame %d, step %lld: a deep overlap: %s and %s overlap by %.3g "
                      "mm, more than a tenth of the limit that stops the run "
                      "(dem.max_overlap_fraction); the contact forces there are suspect",
                      frame, static_cast<long long>(run.frame_steps),
                      grain_name(project, pm.model, st.deepest_overlap_first).c_str(),
                      other.c_str(), st.window_deepest_overlap * 1e3);
        progress.message(line);
      }
      if (!warned_energy) {
        const FastestBody fastest = fastest_body(sim.state());
        const double bound = gravity_speed_bound(pm.model, height, sim.fire_active());
        if (fastest.speed > energy_jump_speed_factor * bound) {
          warned_energy = true;
          char line[400];
          std::snprintf(line, sizeof line,
                        "warning: frame %d, step %lld: an energy jump: %s moves at %.3g m/s, "
                        "%.1f times the fastest gravity gives a grain from rest (%.3g m/s); "
                        "the energy came from a contact or a bond (an unstable contact, or "
                        "grains pushed into each other), so this frame's forces are suspect",
                        frame, static_cast<long long>(run.frame_steps),
                        grain_name(project, pm.model, fastest.body).c_str(), fastest.speed,
                        fastest.speed / bound, bound);
          progress.message(line);
        }
      }
      const double ke = sim.energies().kinetic();
      // The forces averaged over the steps since the last check: a grain chattering
      // around its rest is balanced on average (docs/algorithms.md).
      const double ratio = sim.statistics().window_unbalanced_force_ratio;
      sim.restart_force_window();
      window_ratio = ratio;
      converged =
          ke < pm.kinetic_energy_threshold &&
          (!needs_force_balance(parameters) || ratio < parameters.dem.unbalanced_force_tolerance);
      if (!converged && sim.fire_active()) {
        // FIRE can stall: a grain chattering (a force that jumps as a node moves) turns the
        // power negative at nearly every step, which keeps FIRE's step at its floor. When
        // that lasts `fire_stall_checks` checks without the ratio falling by a tenth, the
        // damped dynamics finish the frame from where FIRE left it.
        if (fire_stalled(ratio, sim.step_size(), pm.model.time_step, run.best_ratio,
                         run.checks_without_progress)) {
          sim.set_fire_active(false);
          char line[160];
          std::snprintf(line, sizeof line,
                        "frame %d: FIRE stalled at unbalanced %.3g after %lld steps; the damped "
                        "dynamics go on",
                        frame, ratio, static_cast<long long>(run.frame_steps));
          progress.message(line);
        }
      }
      const double fraction =
          (static_cast<double>(run.frame_cursor) +
           std::min(0.99, static_cast<double>(run.frame_steps) / static_cast<double>(max_steps))) /
          static_cast<double>(frames.size());
      char detail[224];
      std::snprintf(detail, sizeof detail,
                    "frame %d, step %lld, KE %.3g J, unbalanced %.3g, %zu asleep, largest "
                    "contact %zu nodes",
                    frame, static_cast<long long>(run.frame_steps), ke, ratio,
                    sim.statistics().sleeping_bodies, sim.statistics().largest_contact_nodes);
      progress.update(fraction, detail);
      if (options.on_snapshot &&
          std::chrono::duration<double>(std::chrono::steady_clock::now() - last_snapshot).count() >=
              options.snapshot_interval_s) {
        SimulationFrame snapshot = sim.frame(frame);
        snapshot.steps = run.frame_steps;
        options.on_snapshot(std::move(snapshot));
        last_snapshot = std::chrono::steady_clock::now();
      }
      if (converged)
        break;
      const bool stop = options.stop_after_steps > 0 && steps_this_call >= options.stop_after_steps;
      if (progress.cancelled() || stop) {
        checkpoint_now();
        throw Cancelled();
      }
      if (std::chrono::duration<double>(std::chrono::steady_clock::now() - last_checkpoint)
              .count() > options.checkpoint_interval_s)
        checkpoint_now();
    }
    SimulationFrame record = sim.frame(frame);
    record.steps = run.frame_steps;
    record.unbalanced_force_ratio = window_ratio;
    SimulatedFrame summary;
    summary.frame_index = frame;
    summary.removed = run.frame_removed;
    summary.steps = run.frame_steps;
    summary.kinetic_energy = sim.energies().kinetic();
    summary.unbalanced_force_ratio = window_ratio;
    summary.converged = converged;
    summary.largest_contact_nodes = run.largest_contact_nodes;
    summary.contact_step_ratio = run.contact_step_ratio;
    summary.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - frame_started).count();
    if (!converged)
      progress.message("frame " + std::to_string(frame) + ": no equilibrium after " +
                       std::to_string(run.frame_steps) + " steps (dem.max_steps_per_frame)");
    if (!options.checkpoint.empty())
      save_frame_file(options.checkpoint, fingerprint, run.frame_cursor, record, summary);
    run.frames.push_back(std::move(record));
    run.report.push_back(summary);
    ++run.frame_cursor;
    run.removal_done = false;
    run.frame_steps = 0;
    checkpoint_now();
  }
  progress.update(1);

  for (std::size_t k = 0; k < run.frames.size(); ++k)
    if (run.frames[k].frame_index >= options.first_frame) {
      result.frames.push_back(std::move(run.frames[k]));
      result.report.push_back(run.report[k]);
    }
  for (const SimulatedFrame& f : result.report)
    result.total_steps += f.steps;
  result.bodies = pm.model.size();
  result.dropped_non_physical = pm.dropped_non_physical;
  result.without_avatar = pm.without_avatar;
  result.contracted = pm.contracted;
  result.worst_overlap_before = pm.worst_overlap_before;
  result.worst_overlap_after = pm.worst_overlap_after;
  result.time_step = pm.model.time_step;
  result.kinetic_energy_threshold = pm.kinetic_energy_threshold;
  result.relaxation_steps = run.relaxation_steps;
  result.relaxed_overlap = run.relaxed_overlap;
  result.relaxation_converged = run.relaxation_converged;
  result.bonds_created = run.bonds_created;
  return result;
}

}  // namespace

std::filesystem::path checkpoint_frame_path(const std::filesystem::path& checkpoint,
                                            std::size_t cursor) {
  char suffix[32];
  std::snprintf(suffix, sizeof suffix, ".frame-%04zu", cursor);
  return std::filesystem::path(checkpoint.string() + suffix);
}

void remove_checkpoint(const std::filesystem::path& checkpoint) {
  std::error_code ignored;
  std::filesystem::remove(checkpoint, ignored);
  // The frame files are numbered from 0 without gaps: a run writes them in order.
  for (std::size_t cursor = 0;
       std::filesystem::remove(checkpoint_frame_path(checkpoint, cursor), ignored); ++cursor) {
  }
}

void apply_simulate_result(Project& project, SimulateResult result, const Parameters& parameters) {
  project.simulation_frames = std::move(result.frames);
  project.parameters.dem = parameters.dem;
  project.parameters.bonds = parameters.bonds;
  project.set_provenance(make_provenance("simulate", parameters, {"stage:segment", "stage:track"}));
}

}  // namespace burrow::dem
