#include "burrow/ui/slice_views.h"

#include <vtkRenderer.h>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QGridLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QMouseEvent>
#include <QSignalBlocker>
#include <QSlider>
#include <QVBoxLayout>
#include <QWheelEvent>
#include <cmath>
#include <limits>

#include "burrow/avatar/slice_labels.h"
#include "burrow/scene/explorer_scene.h"
#include "burrow/ui/vtk_view.h"

namespace burrow::ui {

namespace {
constexpr std::array<scene::SliceAxis, 3> axes{scene::SliceAxis::axial, scene::SliceAxis::coronal,
                                               scene::SliceAxis::sagittal};
const char* const axis_titles[] = {"Sagittal", "Coronal", "Axial"};
}  // namespace

SliceViews::SliceViews(QWidget* parent) : QWidget(parent) {
  setObjectName("sliceViews");
  auto* column = new QVBoxLayout(this);
  column->setContentsMargins(2, 2, 2, 2);
  auto* bar = new QHBoxLayout;
  scan_ = new QComboBox(this);
  scan_->setObjectName("sliceScan");
  scan_->setSizeAdjustPolicy(QComboBox::AdjustToContents);
  scan_->setToolTip(tr("The scan to slice: the high-resolution reference or a frame"));
  overlay_ = new QComboBox(this);
  overlay_->setObjectName("sliceOverlay");
  overlay_->addItem(tr("No labels"), -1);
  overlay_->addItem(tr("Grain labels"), static_cast<int>(scene::GrainColouring::grain));
  overlay_->addItem(tr("Removal scan"), static_cast<int>(scene::GrainColouring::removal_frame));
  overlay_->addItem(tr("Volume"), static_cast<int>(scene::GrainColouring::volume));
  overlay_->addItem(tr("Local porosity"), static_cast<int>(scene::GrainColouring::porosity));
  overlay_->setCurrentIndex(1);
  overlay_->setToolTip(tr("Colour the grains present at this scan by their avatars"));
  opacity_ = new QSlider(Qt::Horizontal, this);
  opacity_->setRange(0, 100);
  opacity_->setValue(40);
  opacity_->setMaximumWidth(90);
  opacity_->setToolTip(tr("Label opacity"));
  window_ = new QDoubleSpinBox(this);
  window_->setObjectName("sliceWindow");
  window_->setRange(1e-6, 1e9);
  window_->setDecimals(1);
  window_->setPrefix(tr("W "));
  level_ = new QDoubleSpinBox(this);
  level_->setObjectName("sliceLevel");
  level_->setRange(-1e9, 1e9);
  level_->setDecimals(1);
  level_->setPrefix(tr("L "));
  for (QWidget* w : std::initializer_list<QWidget*>{scan_, overlay_, opacity_, window_, level_}) {
    bar->addWidget(w);
  }
  bar->addStretch(1);
  column->addLayout(bar);
  auto* grid = new QGridLayout;
  for (std::size_t k = 0; k < 3; ++k) {
    const scene::SliceAxis axis = axes[k];
    const auto a = static_cast<std::size_t>(axis);
    auto* view = new VtkView(this);
    view->setObjectName(QStringLiteral("slice%1").arg(axis_titles[a]));
    view->setMinimumSize(120, 120);
    view->renderer()->GradientBackgroundOff();
    view->renderer()->SetBackground(0.05, 0.05, 0.06);
    view->setToolTip(tr("%1 slice: click to place the linked cursor, wheel to step slices, "
                        "right-drag to zoom, middle-drag to pan")
                         .arg(axis_titles[a]));
    views_[a] = view;
    scenes_[a] = std::make_unique<scene::SliceScene>(view->renderer());
    auto* slider = new QSlider(Qt::Horizontal, this);
    slider->setObjectName(QStringLiteral("slider%1").arg(axis_titles[a]));
    sliders_[a] = slider;
    auto* cell = new QVBoxLayout;
    cell->addWidget(view, 1);
    cell->addWidget(slider);
    grid->addLayout(cell, 0, static_cast<int>(k));
    connect(slider, &QSlider::valueChanged, this, [this, a](int value) {
      scenes_[a]->set_slice(value);
      refresh_overlay(a);
      views_[a]->request_render();
    });
    view->set_input_filter([this, a, view](QInputEvent* event) {
      if (scenes_[a]->empty()) {
        return false;
      }
      if (event->type() == QEvent::Wheel) {
        auto* wheel = static_cast<QWheelEvent*>(event);
        if (wheel->modifiers() & Qt::ControlModifier) {
          return false;  // zoom, as in the 3D view
        }
        const int step = wheel->angleDelta().y() > 0 ? 1 : (wheel->angleDelta().y() < 0 ? -1 : 0);
        sliders_[a]->setValue(sliders_[a]->value() + step);
        return true;
      }
      if (event->type() == QEvent::MouseButtonPress || event->type() == QEvent::MouseMove) {
        auto* mouse = static_cast<QMouseEvent*>(event);
        const bool left = event->type() == QEvent::MouseButtonPress
                              ? mouse->button() == Qt::LeftButton
                              : (mouse->buttons() & Qt::LeftButton) != 0;
        if (!left) {
          return false;
        }
        const auto p = view->display_point(mouse->position());
        if (const auto point = scenes_[a]->point_at(p[0], p[1])) {
          set_cursor(*point);
        }
        return true;  // left button places the cursor; it does not rotate a slice
      }
      return event->type() == QEvent::MouseButtonRelease &&
             static_cast<QMouseEvent*>(event)->button() == Qt::LeftButton;
    });
  }
  column->addLayout(grid, 1);
  status_ = new QLabel(tr("No scan loaded"), this);
  status_->setObjectName("sliceStatus");
  column->addWidget(status_);

  connect(scan_, &QComboBox::currentIndexChanged, this, [this] {
    if (chosen_scan() >= 0 && chosen_scan() != shown_scan_) {
      Q_EMIT scan_requested(chosen_scan());
    }
  });
  connect(overlay_, &QComboBox::currentIndexChanged, this, [this] {
    for (std::size_t a = 0; a < 3; ++a) {
      refresh_overlay(a);
    }
    render_all();
  });
  connect(opacity_, &QSlider::valueChanged, overlay_, [this] {
    for (std::size_t a = 0; a < 3; ++a) {
      refresh_overlay(a);
    }
    render_all();
  });
  const auto window_level = [this] {
    for (auto& s : scenes_) {
      s->set_window_level(window_->value(), level_->value());
    }
    render_all();
  };
  connect(window_, &QDoubleSpinBox::valueChanged, this, window_level);
  connect(level_, &QDoubleSpinBox::valueChanged, this, window_level);
}

SliceViews::~SliceViews() = default;

void SliceViews::set_project(std::shared_ptr<const Project> project) {
  // The same scan in the new project (a stage's result, an undo): keep its voxels and
  // slices, redraw the labels from the new project's grains and removals.
  const int keep = shown_scan_;
  const bool same_scan = keep >= 0 && project != nullptr && project_ != nullptr &&
                         static_cast<std::size_t>(keep) < project->scans.size() &&
                         project->scans[static_cast<std::size_t>(keep)].volume.dims ==
                             project_->scans[static_cast<std::size_t>(keep)].volume.dims &&
                         project->scans[static_cast<std::size_t>(keep)].volume.source_path ==
                             project_->scans[static_cast<std::size_t>(keep)].volume.source_path;
  if (same_scan) {
    project_ = std::move(project);
    refill_scan_list();
    for (std::size_t a = 0; a < 3; ++a) {
      refresh_overlay(a);
    }
    render_all();
    return;
  }
  clear();
  project_ = std::move(project);
  refill_scan_list();
  if (project_ != nullptr) {
    status_->setText(project_->scans.empty() ? tr("The project has no scans")
                                             : tr("Choose a scan, or open this panel, to load it"));
  }
}

void SliceViews::refill_scan_list() {
  const QSignalBlocker block(scan_);
  scan_->clear();
  if (project_ == nullptr) {
    return;
  }
  for (std::size_t k = 0; k < project_->scans.size(); ++k) {
    const Scan& s = project_->scans[k];
    const auto& d = s.volume.dims;
    scan_->addItem(QStringLiteral("%1 (%2×%3×%4, %5 mm)")
                       .arg(QString::fromStdString(s.name))
                       .arg(d[0])
                       .arg(d[1])
                       .arg(d[2])
                       .arg(s.volume.spacing[0] * 1e3),
                   static_cast<int>(k));
  }
  if (shown_scan_ >= 0) {
    scan_->setCurrentIndex(scan_->findData(shown_scan_));
  }
}

void SliceViews::clear() {
  for (auto& s : scenes_) {
    s->clear();
  }
  volume_ = nullptr;
  shown_scan_ = -1;
  cursor_.reset();
  render_all();
}

int SliceViews::chosen_scan() const {
  return scan_->currentData().isValid() ? scan_->currentData().toInt() : -1;
}

void SliceViews::show_volume(std::size_t scan_index, std::shared_ptr<const Volume> volume) {
  if (project_ == nullptr || scan_index >= project_->scans.size() || volume == nullptr ||
      volume->dims != project_->scans[scan_index].volume.dims) {
    return;  // the project changed while the scan loaded
  }
  volume_ = std::move(volume);
  shown_scan_ = static_cast<int>(scan_index);
  {
    const QSignalBlocker block(scan_);
    scan_->setCurrentIndex(scan_->findData(shown_scan_));
  }
  for (std::size_t a = 0; a < 3; ++a) {
    scenes_[a]->show(volume_, static_cast<scene::SliceAxis>(a));
    const QSignalBlocker block(sliders_[a]);
    sliders_[a]->setRange(0, static_cast<int>(scenes_[a]->slice_count()) - 1);
    sliders_[a]->setValue(static_cast<int>(scenes_[a]->slice()));
  }
  const auto [low, high] = scenes_[0]->value_range();
  {
    const QSignalBlocker b1(window_), b2(level_);
    window_->setValue(high - low);
    level_->setValue(0.5 * (low + high));
  }
  for (std::size_t a = 0; a < 3; ++a) {
    refresh_overlay(a);
  }
  const Scan& s = project_->scans[scan_index];
  status_->setText(tr("%1: values %2–%3; %4 grains in the project")
                       .arg(QString::fromStdString(s.name))
                       .arg(low)
                       .arg(high)
                       .arg(project_->grains.size()));
  render_all();
}

void SliceViews::set_cursor(const Vec3& point) {
  cursor_ = point;
  for (std::size_t a = 0; a < 3; ++a) {
    if (scenes_[a]->empty()) {
      continue;
    }
    scenes_[a]->set_cursor(point);
    const int index = static_cast<int>(scenes_[a]->slice_of(point));
    if (sliders_[a]->value() != index) {
      sliders_[a]->setValue(index);  // redraws that view's slice and labels
    }
  }
  render_all();
}

void SliceViews::refresh_overlay(std::size_t a) {
  scene::SliceScene& s = *scenes_[a];
  if (s.empty() || project_ == nullptr || shown_scan_ < 0) {
    return;
  }
  const int mode = overlay_->currentData().toInt();
  if (mode < 0 || project_->grains.size() == 0) {
    s.set_labels({}, 0);
    return;
  }
  const Scan& scan = project_->scans[static_cast<std::size_t>(shown_scan_)];
  std::vector<std::uint8_t> present(project_->grains.size(), 1);
  const auto& removal = project_->excavation.removal_frame;
  for (std::size_t r = 0; r < removal.size() && r < present.size(); ++r) {
    present[r] = (removal[r] < 0 || removal[r] > scan.frame_index) ? 1 : 0;
  }
  const auto labels =
      avatar::label_slice(project_->avatars, project_->grains, *volume_, static_cast<int>(a),
                          s.slice(), scan.to_reference, present);
  const double opacity = opacity_->value() / 100.0;
  const auto colouring = static_cast<scene::GrainColouring>(mode);
  if (colouring == scene::GrainColouring::grain) {
    s.set_labels(labels, opacity);
    return;
  }
  const std::vector<float> values = scene::grain_values(*project_, colouring, scan.frame_index);
  double low = std::numeric_limits<double>::infinity(), high = -low;
  for (const float v : values) {
    if (!std::isnan(v)) {
      low = std::min<double>(low, v);
      high = std::max<double>(high, v);
    }
  }
  if (!std::isfinite(low)) {
    low = 0;
    high = 1;
  } else if (!(low < high)) {
    high = low + 1;
  }
  s.set_labels(labels, opacity, values, "viridis", low, high);
}

void SliceViews::render_all() {
  for (VtkView* v : views_) {
    if (v != nullptr) {
      v->request_render();
    }
  }
}

}  // namespace burrow::ui
