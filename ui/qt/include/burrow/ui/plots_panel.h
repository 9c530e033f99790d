#pragma once
// The Plots panel (Qt Charts): digging angle and radius along the selected tunnel; removed
// against kept grain volumes with the Kolmogorov–Smirnov result; kinetic energy and
// unbalanced force of each simulated scan; and the mean contact force on the grains lining
// the tunnels against far grains per scan; and, while a simulation runs, its kinetic energy
// against steps; and the sand's porosity by height with its bulk value. Each plot exports as
// PNG, SVG or CSV. The plots are computed on a worker thread (project_plots.h); the panel
// shows the last ones computed until newer ones arrive.

#include <QString>
#include <QWidget>
#include <memory>
#include <optional>
#include <thread>
#include <vector>

#include "burrow/model/project.h"
#include "burrow/ui/project_plots.h"

class QChart;
class QChartView;
class QTabWidget;

namespace burrow::ui {

class GuiMailbox;

/// CSV of a plot: one row per point, columns series, x, y.
[[nodiscard]] QString plot_csv(const PlotData& plot);
/// A self-contained SVG of a plot (axes, ticks, lines or bars, legend) `width`×`height`.
[[nodiscard]] QString plot_svg(const PlotData& plot, int width = 800, int height = 500);

class PlotsPanel : public QWidget {
  Q_OBJECT
 public:
  using Plot = PlotKind;
  using enum PlotKind;
  explicit PlotsPanel(QWidget* parent = nullptr);
  ~PlotsPanel() override;
  /// Redraws every plot from `project`, the tunnel plots for `tunnel_id` (−1: the longest),
  /// once a worker has computed them. Requests made meanwhile replace each other: only the
  /// latest is computed next. Only the along-tunnel plot is recomputed while the project
  /// (the same object, with the same parameters) stays: the others do not depend on the
  /// tunnels. `project`'s grains, excavation, simulation frames and porosity must not be
  /// edited in place while it is shown (the window replaces the whole project instead).
  void show_project(const std::shared_ptr<const Project>& project, int tunnel_id);
  /// Whether plots are being computed or wait to be.
  [[nodiscard]] bool computing() const { return computing_ || pending_.has_value(); }
  /// Blocks until the plots requested so far are drawn. For tests and --screenshot; the
  /// GUI never calls it.
  void wait_for_idle();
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
  void start_pending();
  void receive(ProjectPlots plots, bool failed);

  QTabWidget* tabs_{nullptr};
  std::vector<QChartView*> views_;
  std::vector<PlotData> data_{plot_kind_count};
  std::int64_t live_steps_before_ = 0, live_last_steps_ = 0;
  std::int32_t live_frame_ = -1;
  // The worker: one computation at a time; the newest request waits in pending_.
  std::thread worker_;
  GuiMailbox* mailbox_;  ///< the worker's plots, to the GUI thread
  bool computing_ = false;
  std::optional<PlotInputs> pending_;
  // What the plots that do not depend on the tunnels were last requested for.
  std::weak_ptr<const Project> whole_project_;
  Parameters whole_parameters_;
};

}  // namespace burrow::ui
