#include "burrow/ui/project_plots.h"

#include <QCoreApplication>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "burrow/analysis/tunnel_forces.h"
#include "burrow/model/porosity_queries.h"
#include "burrow/tunnel/statistics.h"

namespace burrow::ui {

namespace {

// The panel's translation context: these strings were its own before they moved here.
QString tr(const char* text) {
  return QCoreApplication::translate("burrow::ui::PlotsPanel", text);
}

const Tunnel* chosen_tunnel(const std::vector<Tunnel>& tunnels, int id) {
  const Tunnel* best = nullptr;
  for (const Tunnel& t : tunnels) {
    if (t.id == id) {
      return &t;
    }
    if (!t.samples.empty() &&
        (best == nullptr || t.samples.back().arc_length > best->samples.back().arc_length)) {
      best = &t;
    }
  }
  return best;
}

// A histogram of log10(volume) (grain volumes span decades) as a fraction per bin.
PlotSeries histogram(const QString& name, const std::vector<double>& log_values, double low,
                     double width, int bins) {
  PlotSeries s{name, {}, true};
  std::vector<double> counts(static_cast<std::size_t>(bins), 0);
  for (const double v : log_values) {
    const int b = std::clamp(static_cast<int>((v - low) / width), 0, bins - 1);
    counts[static_cast<std::size_t>(b)] += 1;
  }
  for (int b = 0; b < bins; ++b) {
    s.points.emplace_back(low + b * width, log_values.empty()
                                               ? 0.0
                                               : counts[static_cast<std::size_t>(b)] /
                                                     static_cast<double>(log_values.size()));
  }
  return s;
}

PlotData along_tunnel_plot(const PlotInputs& in, const tunnel::TunnelStatistics& stats) {
  PlotData along;
  along.x_label = tr("arc length (mm)");
  along.y_label = tr("digging angle (°)");
  const Tunnel* t = chosen_tunnel(in.tunnels, in.tunnel_id);
  if (t == nullptr) {
    along.title = tr("No tunnels");
    return along;
  }
  along.title = tr("Tunnel %1").arg(t->id);
  PlotSeries angle{tr("digging angle (°)"), {}, false};
  // The paper's hull radius names the shared right axis; the wall radius beside it.
  PlotSeries radius{tr("radius (mm)"), {}, false, true};
  PlotSeries wall{tr("wall radius (mm)"), {}, false, true};
  for (const TunnelSample& s : t->samples) {
    angle.points.emplace_back(s.arc_length * 1e3, s.digging_angle * 180 / std::numbers::pi);
    radius.points.emplace_back(s.arc_length * 1e3, s.radius > 0 ? s.radius * 1e3 : std::nan(""));
    wall.points.emplace_back(s.arc_length * 1e3,
                             s.wall_radius > 0 ? s.wall_radius * 1e3 : std::nan(""));
  }
  // The tunnel as one tube: a level line over its length.
  PlotSeries tube{tr("tube radius (mm)"), {}, false, true};
  for (const tunnel::TunnelSummary& summary : stats.tunnels)
    if (summary.id == t->id && summary.tube_radius > 0 && !t->samples.empty())
      for (const TunnelSample* s : {&t->samples.front(), &t->samples.back()})
        tube.points.emplace_back(s->arc_length * 1e3, summary.tube_radius * 1e3);
  along.series = {angle, radius, wall, tube};
  return along;
}

// Removed against kept volumes.
PlotData volume_plot(const Project& p, const tunnel::TunnelStatistics& stats) {
  PlotData vol;
  vol.x_label = tr("log10 grain volume (mm³)");
  vol.y_label = tr("fraction of grains");
  std::vector<double> removed, kept;
  const auto& removal = p.excavation.removal_frame;
  for (std::size_t r = 0; r < p.grains.size(); ++r) {
    if (p.grains.volume[r] <= 0) {
      continue;
    }
    const double v = std::log10(p.grains.volume[r] * 1e9);
    (r < removal.size() && removal[r] >= 0 ? removed : kept).push_back(v);
  }
  if (!stats.volumes_known || removed.empty() || kept.empty()) {
    vol.title = tr("No removals with volumes (segment and track first)");
    return vol;
  }
  double low = std::numeric_limits<double>::infinity(), high = -low;
  for (const auto* values : {&removed, &kept}) {
    for (const double v : *values) {
      low = std::min(low, v);
      high = std::max(high, v);
    }
  }
  const int bins = 24;
  const double width = std::max(1e-9, (high - low) / bins);
  vol.series = {histogram(tr("removed (%1)").arg(removed.size()), removed, low, width, bins),
                histogram(tr("kept (%1)").arg(kept.size()), kept, low, width, bins)};
  vol.title = tr("Removed vs kept: KS D = %1, p = %2")
                  .arg(stats.volume_ks.statistic, 0, 'f', 3)
                  .arg(stats.volume_ks.p_value, 0, 'g', 3);
  return vol;
}

// The simulation's equilibria.
PlotData simulation_plot(const Project& p) {
  PlotData sim;
  sim.title = p.simulation_frames.empty() ? tr("Not simulated") : tr("Equilibrium per scan");
  sim.x_label = tr("scan");
  sim.y_label = tr("log10 value");
  PlotSeries energy{tr("log10 kinetic energy (J)"), {}, false};
  PlotSeries unbalanced{tr("log10 unbalanced force ratio"), {}, false};
  for (const SimulationFrame& f : p.simulation_frames) {
    energy.points.emplace_back(f.frame_index,
                               f.kinetic_energy > 0 ? std::log10(f.kinetic_energy) : std::nan(""));
    unbalanced.points.emplace_back(f.frame_index, f.unbalanced_force_ratio > 0
                                                      ? std::log10(f.unbalanced_force_ratio)
                                                      : std::nan(""));
  }
  if (!p.simulation_frames.empty()) {
    sim.series = {energy, unbalanced};
  }
  return sim;
}

// Forces near the tunnels against far from them.
PlotData force_plot(const Project& p, const Parameters& parameters) {
  PlotData force;
  force.x_label = tr("scan");
  force.y_label = tr("mean Σ|F| per grain (N)");
  if (p.simulation_frames.empty() || p.excavation.removal_frame.empty()) {
    force.title = tr("Not simulated");
    return force;
  }
  const double surface = parameters.tunnel.surface_distance_mm * 1e-3;
  const auto frames = analysis::tunnel_forces(p, surface, 10e-3);
  PlotSeries near{tr("lining the tunnels"), {}, false};
  PlotSeries far{tr("far (> 10 mm)"), {}, false};
  PlotSeries matched{tr("far, depth-matched"), {}, false};
  for (const auto& f : frames) {
    if (f.surface_grains == 0) {
      continue;
    }
    near.points.emplace_back(f.frame_index, f.surface_mean_force);
    far.points.emplace_back(f.frame_index, f.far_grains > 0 ? f.far_mean_force : std::nan(""));
    matched.points.emplace_back(
        f.frame_index, f.depth_matched_grains > 0 ? f.depth_matched_far_force : std::nan(""));
  }
  force.series = {near, far, matched};
  force.title = tr("Contact forces near and far from the tunnels");
  return force;
}

// The sand's porosity: the windows' mean per layer against height, and the bulk value.
PlotData porosity_plot(const Project& p) {
  PlotData pore;
  pore.x_label = tr("porosity");
  pore.y_label = tr("height (mm)");
  const std::vector<PorosityLayer> layers = porosity_by_height(p.porosity);
  if (layers.empty()) {
    pore.title = tr("No porosity measured (segment the scan first)");
    return pore;
  }
  PlotSeries profile{tr("mean of the windows at this height"), {}, false};
  for (const PorosityLayer& layer : layers) {
    profile.points.emplace_back(layer.porosity, layer.z * 1e3);
  }
  PlotSeries bulk{tr("bulk"), {}, false};
  bulk.points = {{p.porosity.bulk, layers.front().z * 1e3},
                 {p.porosity.bulk, layers.back().z * 1e3}};
  pore.series = {profile, bulk};
  pore.title = tr("Porosity: bulk %1, windows of %2 mm")
                   .arg(p.porosity.bulk, 0, 'f', 3)
                   .arg(p.porosity.window * 1e3, 0, 'g', 3);
  return pore;
}

}  // namespace

ProjectPlots project_plots(const PlotInputs& in) {
  const Project& p = *in.project;
  const auto stats =
      tunnel::tunnel_statistics(in.tunnels, p.grains, p.excavation, in.parameters.tunnel);
  ProjectPlots plots;
  const auto at = [&plots](PlotKind k) -> std::optional<PlotData>& {
    return plots[static_cast<std::size_t>(k)];
  };
  at(PlotKind::along_tunnel) = along_tunnel_plot(in, stats);
  if (!in.tunnels_only) {
    at(PlotKind::volumes) = volume_plot(p, stats);
    at(PlotKind::simulation) = simulation_plot(p);
    at(PlotKind::forces) = force_plot(p, in.parameters);
    at(PlotKind::porosity) = porosity_plot(p);
  }
  return plots;
}

}  // namespace burrow::ui
