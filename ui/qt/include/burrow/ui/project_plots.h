#pragma once
// The numbers behind the Plots panel, computed from a project on any thread: the app
// computes them on a worker, since the tunnel statistics alone take ~70 ms on the paper's
// Experiment 1 and the contact forces of a long simulation take longer.

#include <QString>
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "burrow/model/project.h"

namespace burrow::ui {

/// One plotted series as numbers, for CSV and SVG export.
struct PlotSeries {
  QString name;
  std::vector<std::pair<double, double>> points;
  bool bars = false;  ///< a histogram: x is the bin's left edge, bins of equal width
  /// On a second value axis at the right, titled with the series' name (other units).
  bool right_axis = false;
};
struct PlotData {
  QString title, x_label, y_label;
  std::vector<PlotSeries> series;
};

/// The panel's plots, in the order of its tabs.
enum class PlotKind : std::uint8_t { along_tunnel, volumes, simulation, forces, live, porosity };
inline constexpr std::size_t plot_kind_count = 6;

/// What the plots are drawn from, taken on the GUI thread.
struct PlotInputs {
  /// Read only for what the window replaces with the whole project and never edits in
  /// place (grains, excavation, simulation frames, porosity), so a worker may read it while
  /// the user edits tunnels or parameters.
  std::shared_ptr<const Project> project;
  std::vector<Tunnel> tunnels;  ///< copies of what the window edits in place
  Parameters parameters;
  int tunnel_id = -1;  ///< the tunnel of the along-tunnel plot; −1: the longest
  /// Only the along-tunnel plot (a knot edit or another tunnel selected): the others do
  /// not depend on the tunnels.
  bool tunnels_only = false;
};

/// Every plot but the live one (`tunnels_only`: only the along-tunnel plot), by
/// PlotKind; the others are left empty.
using ProjectPlots = std::array<std::optional<PlotData>, plot_kind_count>;
[[nodiscard]] ProjectPlots project_plots(const PlotInputs& inputs);

}  // namespace burrow::ui
