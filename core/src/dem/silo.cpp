#include "burrow/dem/silo.h"

#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <string>

#include "burrow/dem/model.h"
#include "burrow/dem/simulation.h"
#include "burrow/error.h"

namespace burrow::dem {

SiloResult run_silo(const Parameters& parameters, const SiloOptions& options, Progress progress) {
  if (options.hole_diameters_mm.empty() || !(options.silo_radius_mm > 0) ||
      !(options.discharge_time_s > 0) || !std::isfinite(options.discharge_time_s)) {
    throw ParameterError("silo: " + std::to_string(options.hole_diameters_mm.size()) +
                         " holes, radius " + std::to_string(options.silo_radius_mm) +
                         " mm, discharge " + std::to_string(options.discharge_time_s) +
                         " s; expected at least one hole, a positive radius and time");
  }
  for (const double hole : options.hole_diameters_mm) {
    if (!(hole > 0) || !(hole <= 2 * options.silo_radius_mm)) {
      throw ParameterError("silo: hole of " + std::to_string(hole) +
                           " mm; expected 0 < diameter ≤ the silo's " +
                           std::to_string(2 * options.silo_radius_mm) + " mm");
    }
  }
  const auto started = std::chrono::steady_clock::now();
  PileOptions fill = options.fill;
  fill.container_radius_mm = options.silo_radius_mm;
  const PileResult filled = run_pile(parameters, fill, progress.sub_range(0, 0.4));

  SiloResult out;
  out.grains = fill.grains;
  out.cohesion = fill.cohesion;
  out.filled_at_rest = filled.converged;
  const double d = fill.grain_diameter_mm * 1e-3;
  const double radius = options.silo_radius_mm * 1e-3;
  const Project& pile = filled.project;
  auto shapes = std::make_shared<AvatarSet>(pile.avatars);
  DemModel base;
  base.shapes = shapes;
  for (std::size_t i = 0; i < pile.grains.size(); ++i) {
    base.add_body(static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(i));
  }
  apply_free_grain_laws(base, parameters, fill.cohesion, d);
  DemState at_rest;
  at_rest.resize(base.size());
  double top = 0;
  for (std::size_t i = 0; i < base.size(); ++i) {
    at_rest.position[i] = pile.grains.centroid[i];
    at_rest.orientation[i] = pile.grains.orientation[i];
    top = std::max(top, pile.grains.centroid[i][2]);
  }
  tbb::task_arena arena(fill.threads > 0 ? fill.threads : tbb::task_arena::automatic);
  const std::int64_t check = 250;
  for (std::size_t h = 0; h < options.hole_diameters_mm.size(); ++h) {
    const double hole = options.hole_diameters_mm[h];
    DemModel model = base;
    model.walls = {floor_with_hole_wall({0, 0, 0}, 0.5e-3 * hole),
                   frustum_side_wall({0, 0, 0}, radius, radius, 2 * top + 4 * d)};
    Simulation sim(model, at_rest);
    const auto total = static_cast<std::int64_t>(options.discharge_time_s / model.time_step);
    SiloRun run;
    run.hole_diameter_mm = hole;
    std::int64_t last_fall = 0;
    std::vector<std::uint8_t> gone(model.size(), 0);
    Progress part =
        progress.sub_range(0.4 + 0.6 * double(h) / double(options.hole_diameters_mm.size()),
                           0.4 + 0.6 * double(h + 1) / double(options.hole_diameters_mm.size()));
    part.begin_step("silo: hole of " + std::to_string(hole) + " mm");
    for (std::int64_t steps = 0; steps < total;) {
      part.check_cancelled();
      const std::int64_t n = std::min(check, total - steps);
      arena.execute([&] { sim.step(n); });
      steps += n;
      std::vector<std::uint32_t> fallen;
      for (std::uint32_t i = 0; i < model.size(); ++i) {
        if (gone[i] == 0 && sim.state().position[i][2] < -2 * d) {
          fallen.push_back(i);
          gone[i] = 1;
        }
      }
      if (!fallen.empty()) {
        sim.remove_bodies(fallen);
        run.discharged += fallen.size();
        last_fall = steps;
      }
      run.steps = steps;
      part.update(double(steps) / double(total), std::to_string(run.discharged) + " of " +
                                                     std::to_string(model.size()) +
                                                     " grains through");
      if (run.discharged == model.size()) {
        break;
      }
    }
    run.fraction = double(run.discharged) / double(model.size());
    run.arrested =
        run.discharged < model.size() && double(run.steps - last_fall) >= 0.4 * double(total);
    out.runs.push_back(run);
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return out;
}

}  // namespace burrow::dem
