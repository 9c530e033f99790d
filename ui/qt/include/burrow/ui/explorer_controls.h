#pragma once
// The controls of the 3D view: the time bar under it (a slider over the reference scan and
// the excavation frames, with play/pause) and the Display panel (what the grains are
// coloured by, how removed grains are drawn, tunnels, force chains and their threshold and
// region). Each change emits the whole ExplorerSettings; camera moves are not settings.

#include <QWidget>
#include <vector>

#include "burrow/scene/explorer_scene.h"

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QSlider;
class QTimer;
class QToolButton;

namespace burrow::ui {

class TimeBar : public QWidget {
  Q_OBJECT
 public:
  explicit TimeBar(QWidget* parent = nullptr);
  /// The moments to step through (scene::time_line) and their labels.
  void set_times(std::vector<int> scans, const QStringList& labels);
  [[nodiscard]] int scan() const;
  void set_scan(int scan);
  [[nodiscard]] QSlider* slider() const { return slider_; }
  void set_playing(bool playing);
  [[nodiscard]] bool playing() const;

 Q_SIGNALS:
  void scan_changed(int scan);

 private:
  std::vector<int> scans_{0};
  QStringList labels_;
  QSlider* slider_{nullptr};
  QLabel* label_{nullptr};
  QToolButton* play_{nullptr};
  QTimer* timer_{nullptr};
};

class DisplayPanel : public QWidget {
  Q_OBJECT
 public:
  explicit DisplayPanel(QWidget* parent = nullptr);
  /// The settings the panel shows, at `scan` (selected_tunnel is the Tunnels panel's).
  [[nodiscard]] scene::ExplorerSettings settings(int scan) const;
  /// Shows `settings` (without emitting changed).
  void show_settings(const scene::ExplorerSettings& settings);

 Q_SIGNALS:
  void changed();

 private:
  QComboBox* colouring_{nullptr};
  QComboBox* colour_map_{nullptr};
  QComboBox* removed_{nullptr};
  QCheckBox* simulated_{nullptr};
  QCheckBox* grains_{nullptr};
  QSlider* opacity_{nullptr};
  QCheckBox* cull_{nullptr};
  QCheckBox* container_{nullptr};
  QCheckBox* tunnels_{nullptr};
  QCheckBox* chains_{nullptr};
  QSlider* threshold_{nullptr};
  QDoubleSpinBox* region_{nullptr};
  QDoubleSpinBox* slab_min_{nullptr};
  QDoubleSpinBox* slab_max_{nullptr};
};

}  // namespace burrow::ui
