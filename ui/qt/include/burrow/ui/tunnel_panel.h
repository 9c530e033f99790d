#pragma once
// The Tunnels panel: which tunnel is selected (its knots become handles in the 3D view),
// its metrics (length, digging angle, radius, aspect ratio), a lock, and its knots as a
// table whose coordinates can be typed. Edits are requests: MainWindow turns each into one
// undoable command, so a typed coordinate, a dragged knot and a deleted one undo alike.

#include <QWidget>
#include <cstddef>

#include "burrow/model/project.h"
#include "burrow/tunnel/knot_edit.h"

class QCheckBox;
class QComboBox;
class QLabel;
class QPushButton;
class QTableWidget;

namespace burrow::ui {

/// Length (mm), mean digging angle (°), mean radius (mm) and mean aspect ratio of a tunnel
/// as one line of text.
[[nodiscard]] QString tunnel_metrics_text(const Tunnel& tunnel);

class TunnelPanel : public QWidget {
  Q_OBJECT
 public:
  explicit TunnelPanel(QWidget* parent = nullptr);
  /// Refills the panel from `project`, keeping the selected tunnel where it still exists.
  void show_project(const Project& project);
  /// Refreshes the selected tunnel's metrics and knots only (while a knot is dragged).
  void refresh_tunnel(const Project& project);
  /// The selected tunnel's id, or −1 for all.
  [[nodiscard]] int selected_id() const;
  void select(int tunnel_id);
  [[nodiscard]] QTableWidget* knot_table() const { return table_; }
  [[nodiscard]] QLabel* metrics_label() const { return metrics_; }

 Q_SIGNALS:
  void selection_changed(int tunnel_id);
  /// `tunnel` indexes Project::tunnels.
  void edit_requested(std::size_t tunnel, const burrow::tunnel::KnotEdit& edit);

 private:
  [[nodiscard]] int selected_index() const;

  const Project* project_{nullptr};
  QComboBox* choice_{nullptr};
  QLabel* metrics_{nullptr};
  QCheckBox* lock_{nullptr};
  QTableWidget* table_{nullptr};
  QPushButton* delete_{nullptr};
  QPushButton* insert_{nullptr};
  bool filling_{false};
};

}  // namespace burrow::ui
