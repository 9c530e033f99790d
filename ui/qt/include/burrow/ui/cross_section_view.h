#pragma once
// The Cross Section view: one scan's section of the selected tunnel at a point chosen with a
// slider along it (scene::CrossSectionPanel, what movie S1 draws per panel): the sand
// behind the plane, the grains removed before the next scan in yellow, the removed
// centroids, their hull and radius, and force branch vectors; with the section's radius
// and aspect ratio as numbers.

#include <QWidget>
#include <memory>

#include "burrow/model/project.h"
#include "burrow/scene/cross_section_panel.h"
#include "burrow/scene/grain_meshes.h"

class QLabel;
class QSlider;

namespace burrow::ui {

class VtkView;

class CrossSectionView : public QWidget {
  Q_OBJECT
 public:
  explicit CrossSectionView(QWidget* parent = nullptr);
  ~CrossSectionView() override;

  /// Shows tunnel `tunnel_id` (−1 or unknown: the longest) of `project` at `scan`. The
  /// project and meshes must stay alive until the next call or clear().
  void show_section(std::shared_ptr<const Project> project,
                    std::shared_ptr<const scene::GrainMeshes> meshes, int tunnel_id, int scan);
  /// Redraws after the tunnel's knots changed (keeps the slider's fraction of the length).
  void refresh();
  void clear();

  [[nodiscard]] VtkView* view() const { return view_; }
  [[nodiscard]] QSlider* slider() const { return slider_; }
  [[nodiscard]] QLabel* info() const { return info_; }
  [[nodiscard]] const scene::CrossSectionPanel* panel() const { return panel_.get(); }

 private:
  void draw();

  VtkView* view_{nullptr};
  QSlider* slider_{nullptr};
  QLabel* info_{nullptr};
  std::shared_ptr<const Project> project_;
  std::shared_ptr<const scene::GrainMeshes> meshes_;
  int tunnel_id_ = -1, scan_ = 0;
  scene::SectionPath path_;
  std::unique_ptr<scene::CrossSectionPanel> panel_;
};

}  // namespace burrow::ui
