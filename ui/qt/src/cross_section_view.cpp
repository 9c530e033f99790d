#include "burrow/ui/cross_section_view.h"

#include <vtkRenderer.h>
#include <QLabel>
#include <QSlider>
#include <QVBoxLayout>
#include <cmath>
#include <numbers>

#include "burrow/ui/vtk_view.h"

namespace burrow::ui {

CrossSectionView::CrossSectionView(QWidget* parent) : QWidget(parent) {
  setObjectName("crossSectionView");
  auto* column = new QVBoxLayout(this);
  column->setContentsMargins(0, 0, 0, 0);
  view_ = new VtkView(this);
  view_->setObjectName("sectionView");
  view_->setMinimumSize(150, 150);
  view_->renderer()->GradientBackgroundOff();
  view_->renderer()->SetBackground(0.07, 0.08, 0.10);
  column->addWidget(view_, 1);
  slider_ = new QSlider(Qt::Horizontal, this);
  slider_->setObjectName("sectionSlider");
  slider_->setRange(0, 0);  // the first tunnel shown opens at its middle
  slider_->setToolTip(tr("Where along the tunnel the section is, from its top end"));
  column->addWidget(slider_);
  info_ = new QLabel(this);
  info_->setObjectName("sectionInfo");
  info_->setWordWrap(true);
  column->addWidget(info_);
  connect(slider_, &QSlider::valueChanged, this, [this] { draw(); });
}

CrossSectionView::~CrossSectionView() {
  clear();
}

void CrossSectionView::clear() {
  panel_.reset();
  path_ = {};
  project_ = nullptr;
  meshes_ = nullptr;
  info_->setText(tr("No tunnel to section (Analysis ▸ Find Tunnels)"));
  view_->request_render();
}

void CrossSectionView::show_section(std::shared_ptr<const Project> project,
                                    std::shared_ptr<const scene::GrainMeshes> meshes, int tunnel_id,
                                    int scan) {
  panel_.reset();
  project_ = std::move(project);
  meshes_ = std::move(meshes);
  tunnel_id_ = tunnel_id;
  scan_ = scan;
  refresh();
}

void CrossSectionView::refresh() {
  panel_.reset();
  if (project_ == nullptr || meshes_ == nullptr || project_->tunnels.empty()) {
    clear();
    return;
  }
  const Tunnel* chosen = nullptr;
  for (const Tunnel& t : project_->tunnels) {
    if (t.id == tunnel_id_) {
      chosen = &t;
    }
  }
  if (chosen == nullptr) {
    for (const Tunnel& t : project_->tunnels) {
      if (!t.samples.empty() &&
          (chosen == nullptr || t.samples.back().arc_length > chosen->samples.back().arc_length)) {
        chosen = &t;
      }
    }
  }
  if (chosen == nullptr || chosen->samples.size() < 2) {
    clear();
    return;
  }
  const double fraction =
      slider_->maximum() > 0 ? double(slider_->value()) / slider_->maximum() : 0.5;
  path_ = scene::section_path(*chosen);
  panel_ = std::make_unique<scene::CrossSectionPanel>(*project_, *meshes_, view_->renderer(), scan_,
                                                      path_, "viridis",
                                                      scene::section_force_scale(*project_), 14);
  const int last = static_cast<int>(path_.samples.size()) - 1;
  {
    const QSignalBlocker block(slider_);
    slider_->setRange(0, last);
    slider_->setValue(static_cast<int>(std::lround(fraction * last)));
  }
  draw();
}

void CrossSectionView::draw() {
  if (panel_ == nullptr || path_.samples.empty()) {
    return;
  }
  const auto i = static_cast<std::size_t>(
      std::clamp(slider_->value(), 0, static_cast<int>(path_.samples.size()) - 1));
  const TunnelSample& s = path_.samples[i];
  panel_->draw(s, path_.up[i]);
  const auto& c = panel_->section();
  info_->setText(
      tr("%1 mm from the top end · digging %2° · %3 removed centroids · hull radius %4 mm · "
         "wall radius %5 mm · eigenvalue ratio %6 · %7 grains removed next · %8 force vectors")
          .arg(std::abs(s.arc_length - path_.samples.front().arc_length) * 1e3, 0, 'f', 2)
          .arg(s.digging_angle * 180 / std::numbers::pi, 0, 'f', 1)
          .arg(panel_->centroid_count())
          .arg(c.radius * 1e3, 0, 'f', 3)
          .arg(panel_->wall_radius() * 1e3, 0, 'f', 3)
          .arg(c.eigenvalue_ratio, 0, 'f', 2)
          .arg(panel_->next_removed_count())
          .arg(panel_->force_count()));
  view_->request_render();
}

}  // namespace burrow::ui
