#pragma once
// The Plots panel (Qt Charts): digging angle and radius along the selected tunnel; removed
// against kept grain volumes with the Kolmogorov–Smirnov result; kinetic energy and
// unbalanced force of each simulated scan; and the mean contact force on the grains lining
// the tunnels against far grains per scan; and, while a simulation runs, its kinetic energy
// against steps; and the sand's porosity by height with its bulk value. Each plot exports as
// PNG, SVG or CSV.

#include <QString>
#include <QWidget>
#include <vector>

#include "burrow/model/project.h"

class QChart;
class QChartView;
class QTabWidget;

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

/// CSV of a plot: one row per point, columns series, x, y.
[[nodiscard]] QString plot_csv(const PlotData& plot);
/// A self-contained SVG of a plot (axes, ticks, lines or bars, legend) `width`×`height`.
[[nodiscard]] QString plot_svg(const PlotData& plot, int width = 800, int height = 500);

class PlotsPanel : public QWidget {
  Q_OBJECT
 public:
  enum Plot { along_tunnel = 0, volumes = 1, simulation = 2, forces = 3, live = 4, porosity = 5 };
  explicit PlotsPanel(QWidget* parent = nullptr);
  /// Redraws every plot from `project`, the tunnel plots for `tunnel_id` (−1: the longest).
  void show_project(const Project& project, int tunnel_id);
  /// The Live plot: kinetic energy and unbalanced force against the steps of a running
  /// simulation, one point per published snapshot.
  void add_live_point(const SimulationFrame& snapshot);
  void clear_live();
  [[nodiscard]] const PlotData& data(Plot plot) const {
    return data_[static_cast<std::size_t>(plot)];
  }
  [[nodiscard]] QTabWidget* tabs() const { return tabs_; }
  /// Writes the shown plot to `path` as PNG, SVG or CSV (by its extension), atomically.
  /// Throws burrow::FileError.
  void export_plot(Plot plot, const QString& path) const;

 private:
  void draw(Plot plot);

  QTabWidget* tabs_{nullptr};
  std::vector<QChartView*> views_;
  std::vector<PlotData> data_{6};
  std::int64_t live_steps_before_ = 0, live_last_steps_ = 0;
  std::int32_t live_frame_ = -1;
};

}  // namespace burrow::ui
