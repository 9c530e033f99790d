#pragma once
// The Slices panel: axial, coronal and sagittal views of one scan (the reference scan or
// any frame) with window/level, a label overlay from the avatars (grains present at that
// scan, coloured by grain or by removal scan), linked cursors (a click in one view moves
// the other two to that point) and the mouse wheel stepping through slices.

#include <QWidget>
#include <array>
#include <memory>
#include <optional>

#include "burrow/model/project.h"
#include "burrow/scene/slice_scene.h"

class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QSlider;

namespace burrow::ui {

class VtkView;

class SliceViews : public QWidget {
  Q_OBJECT
 public:
  explicit SliceViews(QWidget* parent = nullptr);
  ~SliceViews() override;

  /// Lists `project`'s scans; the volume itself comes with show_volume. A scan already
  /// shown stays when the new project has it too.
  void set_project(std::shared_ptr<const Project> project);
  /// Shows scan `scan_index` (into Project::scans) of the current project; `volume` has
  /// its voxels.
  void show_volume(std::size_t scan_index, std::shared_ptr<const Volume> volume);
  void clear();

  /// The scan chosen in the panel (into Project::scans), −1 without scans.
  [[nodiscard]] int chosen_scan() const;
  /// The scan shown now (−1: none loaded).
  [[nodiscard]] int shown_scan() const { return shown_scan_; }
  /// Moves the cursor (m, the shown scan's frame) and every view's slice to it.
  void set_cursor(const Vec3& point);
  [[nodiscard]] std::optional<Vec3> cursor() const { return cursor_; }

  [[nodiscard]] VtkView* view(scene::SliceAxis axis) const {
    return views_[static_cast<std::size_t>(axis)];
  }
  [[nodiscard]] const scene::SliceScene& scene(scene::SliceAxis axis) const {
    return *scenes_[static_cast<std::size_t>(axis)];
  }
  [[nodiscard]] QSlider* slider(scene::SliceAxis axis) const {
    return sliders_[static_cast<std::size_t>(axis)];
  }

 Q_SIGNALS:
  /// The user picked another scan: its voxels must be loaded (MainWindow runs a job).
  void scan_requested(int scan_index);

 private:
  void refresh_overlay(std::size_t view);
  void refill_scan_list();
  void render_all();

  std::shared_ptr<const Project> project_;
  std::shared_ptr<const Volume> volume_;
  int shown_scan_ = -1;
  std::optional<Vec3> cursor_;
  QComboBox* scan_{nullptr};
  QComboBox* overlay_{nullptr};
  QSlider* opacity_{nullptr};
  QDoubleSpinBox* window_{nullptr};
  QDoubleSpinBox* level_{nullptr};
  QLabel* status_{nullptr};
  std::array<VtkView*, 3> views_{};
  std::array<QSlider*, 3> sliders_{};
  std::array<std::unique_ptr<scene::SliceScene>, 3> scenes_;
};

}  // namespace burrow::ui
