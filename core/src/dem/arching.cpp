#include "burrow/dem/arching.h"

#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <string>

#include "burrow/dem/settled_packing.h"
#include "burrow/dem/shapes.h"
#include "burrow/error.h"
#include "burrow/params/parameters_io.h"

namespace burrow::dem {

namespace {

ArchingResult run(const ArchingOptions& o, const Parameters& parameters, Progress progress) {
  if (o.frames < 1 || !(o.tunnel_radius > 0) || !(o.digging_angle_deg > 0) ||
      !(o.digging_angle_deg <= 90) || !(o.depth_fraction > 0) || !(o.depth_fraction < 1))
    throw ParameterError(
        "arching: frames " + std::to_string(o.frames) + ", tunnel radius " +
        std::to_string(o.tunnel_radius * 1e3) + " mm, angle " +
        std::to_string(o.digging_angle_deg) + "°, depth fraction " +
        std::to_string(o.depth_fraction) +
        "; expected at least 1 frame, a positive radius, an angle in (0, 90] and a fraction in "
        "(0, 1)");
  if (!(o.surface_distance > 0) || !(o.far_distance > o.surface_distance))
    throw ParameterError("arching: surface distance " + std::to_string(o.surface_distance * 1e3) +
                         " mm, far distance " + std::to_string(o.far_distance * 1e3) +
                         " mm; expected a positive surface distance and a larger far one");
  if (o.threads < 0)
    throw ParameterError("arching: --threads " + std::to_string(o.threads) +
                         "; expected a positive count (or 0 for every core)");
  validate(parameters);  // before the settling, not after it
  ArchingResult out;
  SettledPacking packing = settle_frustum_packing({o.grains, o.nodes, o.settle_steps, o.seed},
                                                  progress.sub_range(0, 0.25));
  out.seconds_settling = packing.seconds_settling;
  const DemState& state = packing.simulation->state();
  const DemModel& model = packing.model;
  const std::size_t n = model.size();

  // The project: one grain and one avatar per body, at its settled pose.
  Project& p = out.project;
  p.name = "arching";
  p.parameters = parameters;
  p.container = packing.container;
  Scan reference;
  reference.name = "synthetic packing";
  reference.role = ScanRole::reference;
  reference.volume.spacing = {70e-6, 70e-6, 70e-6};  // the paper's voxel, for its criteria
  p.scans.push_back(reference);
  p.grains.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& axes = packing.class_axes[model.shape[i]];
    const std::uint32_t k = append_ellipsoid(p.avatars, axes, packing.density, o.nodes);
    p.avatars.grain_id[k] = static_cast<std::uint32_t>(i + 1);
    p.avatars.center_of_mass[k] = state.position[i];
    p.avatars.orientation[k] = state.orientation[i];
    p.grains.id[i] = static_cast<std::uint32_t>(i + 1);
    p.grains.centroid[i] = state.position[i];
    p.grains.orientation[i] = state.orientation[i];
    p.grains.volume[i] = 4.0 / 3.0 * std::numbers::pi * axes[0] * axes[1] * axes[2];
    p.grains.radius[i] = axes[0];
    p.grains.equivalent_radius[i] = std::cbrt(axes[0] * axes[1] * axes[2]);
  }
  // The sand's surface: the mean height of the highest tenth of the grains.
  std::vector<double> heights(n);
  for (std::size_t i = 0; i < n; ++i)
    heights[i] = state.position[i][2];
  std::sort(heights.begin(), heights.end(), std::greater<>());
  double surface = 0;
  const std::size_t highest = std::max<std::size_t>(1, n / 10);
  for (std::size_t i = 0; i < highest; ++i)
    surface += heights[i];
  surface /= double(highest);
  out.sand_height = surface - packing.container.axis_center[2];

  // The tunnel: from the surface half its horizontal run before the axis, across it and
  // down; the grains it reaches in frame k are those within the radius of its first k/F.
  const double angle = o.digging_angle_deg * std::numbers::pi / 180;
  const double length = o.depth_fraction * out.sand_height / std::sin(angle);
  const Vec3 mouth{packing.container.axis_center[0] - 0.5 * length * std::cos(angle),
                   packing.container.axis_center[1], surface};
  const Vec3 direction{std::cos(angle), 0, -std::sin(angle)};
  p.excavation.removal_frame.assign(n, Excavation::never_removed);
  p.excavation.moved.assign(n, 0);
  for (int f = 0; f <= o.frames; ++f) {
    p.excavation.frame_indices.push_back(f);
    p.excavation.frame_times_minutes.push_back(10.0 * f);
  }
  const double r2 = o.tunnel_radius * o.tunnel_radius;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& x = state.position[i];
    const Vec3 d{x[0] - mouth[0], x[1] - mouth[1], x[2] - mouth[2]};
    const double along = d[0] * direction[0] + d[1] * direction[1] + d[2] * direction[2];
    const double h2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2] - along * along;
    // Within the radius of the segment from the mouth: of the line beside it, of the
    // mouth itself behind it.
    if (h2 > r2 || (along < 0 && h2 + along * along > r2))
      continue;
    // The first point of the axis within reach of the centre.
    const double reach = std::max(0.0, along - std::sqrt(r2 - h2));
    if (reach > length)
      continue;
    p.excavation.removal_frame[i] =
        std::max(1, std::min(o.frames, 1 + static_cast<int>(reach / length * double(o.frames))));
  }

  SimulateOptions options;
  options.threads = o.threads;
  out.simulation = run_simulate_stage(p, parameters, options, progress.sub_range(0.25, 1));
  apply_simulate_result(p, out.simulation, parameters);
  out.forces = analysis::tunnel_forces(p, o.surface_distance, o.far_distance);
  return out;
}

}  // namespace

ArchingResult run_arching_check(const ArchingOptions& options, const Parameters& parameters,
                                Progress progress) {
  tbb::task_arena arena(options.threads > 0 ? options.threads : tbb::task_arena::automatic);
  return arena.execute([&] { return run(options, parameters, progress); });
}

}  // namespace burrow::dem
