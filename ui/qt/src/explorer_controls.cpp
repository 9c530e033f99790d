#include "burrow/ui/explorer_controls.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QSignalBlocker>
#include <QSlider>
#include <QStyle>
#include <QTimer>
#include <QToolButton>

namespace burrow::ui {

TimeBar::TimeBar(QWidget* parent) : QWidget(parent) {
  setObjectName("timeBar");
  auto* row = new QHBoxLayout(this);
  row->setContentsMargins(6, 2, 6, 2);
  play_ = new QToolButton(this);
  play_->setObjectName("playButton");
  play_->setCheckable(true);
  play_->setIcon(style()->standardIcon(QStyle::SP_MediaPlay));
  play_->setToolTip(tr("Play through the scans (Space)"));
  play_->setShortcut(Qt::Key_Space);
  slider_ = new QSlider(Qt::Horizontal, this);
  slider_->setObjectName("timeSlider");
  slider_->setRange(0, 0);
  slider_->setPageStep(1);
  slider_->setTickPosition(QSlider::TicksBelow);
  slider_->setToolTip(
      tr("The scan shown: the reference scan, then each excavation frame "
         "(← → step; everything drawn follows it)"));
  label_ = new QLabel(tr("reference scan"), this);
  label_->setMinimumWidth(200);
  row->addWidget(play_);
  row->addWidget(slider_, 1);
  row->addWidget(label_);
  timer_ = new QTimer(this);
  timer_->setInterval(700);
  connect(timer_, &QTimer::timeout, this, [this] {
    slider_->setValue(slider_->value() >= slider_->maximum() ? 0 : slider_->value() + 1);
  });
  connect(play_, &QToolButton::toggled, this, &TimeBar::set_playing);
  connect(slider_, &QSlider::valueChanged, this, [this](int i) {
    label_->setText(i < labels_.size() ? labels_[i] : QString());
    Q_EMIT scan_changed(scan());
  });
}

void TimeBar::set_times(std::vector<int> scans, const QStringList& labels) {
  const int keep = scan();
  scans_ = scans.empty() ? std::vector<int>{0} : std::move(scans);
  labels_ = labels;
  const QSignalBlocker block(slider_);
  slider_->setRange(0, static_cast<int>(scans_.size()) - 1);
  set_scan(keep);
  label_->setText(slider_->value() < labels_.size() ? labels_[slider_->value()] : QString());
}

int TimeBar::scan() const {
  const auto i = static_cast<std::size_t>(std::max(0, slider_->value()));
  return i < scans_.size() ? scans_[i] : 0;
}

void TimeBar::set_scan(int scan) {
  for (std::size_t i = 0; i < scans_.size(); ++i) {
    if (scans_[i] == scan) {
      slider_->setValue(static_cast<int>(i));
      return;
    }
  }
  slider_->setValue(0);
}

void TimeBar::set_playing(bool playing) {
  if (play_->isChecked() != playing) {
    play_->setChecked(playing);  // comes back here through toggled
    return;
  }
  play_->setIcon(style()->standardIcon(playing ? QStyle::SP_MediaPause : QStyle::SP_MediaPlay));
  if (playing) {
    timer_->start();
  } else {
    timer_->stop();
  }
}

bool TimeBar::playing() const {
  return timer_->isActive();
}

DisplayPanel::DisplayPanel(QWidget* parent) : QWidget(parent) {
  setObjectName("displayPanel");
  auto* form = new QFormLayout(this);
  colouring_ = new QComboBox(this);
  colouring_->setObjectName("colouring");
  const std::pair<scene::GrainColouring, const char*> colourings[] = {
      {scene::GrainColouring::grain, "Sand tones"},
      {scene::GrainColouring::removal_frame, "Removal scan"},
      {scene::GrainColouring::volume, "Volume (mm³)"},
      {scene::GrainColouring::contact_force, "Contact force Σ|F| (N)"},
      {scene::GrainColouring::coordination, "Coordination"},
      {scene::GrainColouring::porosity, "Local porosity"}};
  for (const auto& [c, label] : colourings) {
    colouring_->addItem(tr(label), static_cast<int>(c));
  }
  colouring_->setToolTip(
      tr("What the grains' colour shows. Forces and the simulated "
         "coordination exist at simulated scans only, the local porosity where "
         "segmentation measured it (grey elsewhere)."));
  form->addRow(tr("Colour by"), colouring_);
  colour_map_ = new QComboBox(this);
  colour_map_->setObjectName("colourMap");
  colour_map_->addItems({"viridis", "inferno", "coolwarm", "grey"});
  form->addRow(tr("Colour map"), colour_map_);
  removed_ = new QComboBox(this);
  removed_->setObjectName("removedGrains");
  removed_->addItem(tr("Hidden"), static_cast<int>(scene::RemovedGrains::hide));
  removed_->addItem(tr("Ghosted"), static_cast<int>(scene::RemovedGrains::ghost));
  removed_->addItem(tr("Highlighted"), static_cast<int>(scene::RemovedGrains::highlight));
  removed_->setCurrentIndex(1);
  removed_->setToolTip(tr("How the grains the ants removed by the scan shown are drawn"));
  form->addRow(tr("Removed grains"), removed_);
  simulated_ = new QCheckBox(tr("Simulated poses"), this);
  simulated_->setChecked(true);
  simulated_->setToolTip(
      tr("At a simulated scan, draw grains where the LS-DEM simulation settled them"));
  form->addRow(simulated_);
  grains_ = new QCheckBox(tr("Grains"), this);
  grains_->setChecked(true);
  opacity_ = new QSlider(Qt::Horizontal, this);
  opacity_->setObjectName("grainOpacity");
  opacity_->setRange(5, 100);
  opacity_->setValue(100);
  opacity_->setToolTip(tr("Grain opacity: lower it to see tunnels and force chains inside"));
  form->addRow(grains_, opacity_);
  cull_ = new QCheckBox(tr("Skip buried grains"), this);
  cull_->setObjectName("cullHidden");
  cull_->setChecked(true);
  cull_->setToolTip(
      tr("While the grains are opaque, do not draw those buried under others: "
         "the same picture, drawn much faster"));
  form->addRow(cull_);
  container_ = new QCheckBox(tr("Container"), this);
  container_->setChecked(true);
  form->addRow(container_);
  tunnels_ = new QCheckBox(tr("Tunnels"), this);
  tunnels_->setChecked(true);
  form->addRow(tunnels_);
  chains_ = new QCheckBox(tr("Force chains"), this);
  chains_->setObjectName("forceChains");
  chains_->setToolTip(
      tr("Branch vectors between contacting grains of the simulated scan, "
         "radius and colour by force"));
  form->addRow(chains_);
  threshold_ = new QSlider(Qt::Horizontal, this);
  threshold_->setObjectName("forceThreshold");
  threshold_->setRange(0, 100);
  threshold_->setValue(20);
  threshold_->setToolTip(
      tr("Hide chains weaker than this fraction of the scan's 99th-percentile force"));
  form->addRow(tr("Threshold"), threshold_);
  region_ = new QDoubleSpinBox(this);
  region_->setObjectName("forceRegion");
  region_->setRange(0, 100);
  region_->setDecimals(1);
  region_->setSuffix(tr(" mm"));
  region_->setSpecialValueText(tr("everywhere"));
  region_->setToolTip(tr("Only chains whose contact lies within this distance of a tunnel"));
  form->addRow(tr("Near tunnels"), region_);
  slab_min_ = new QDoubleSpinBox(this);
  slab_min_->setObjectName("forceSlabMin");
  slab_max_ = new QDoubleSpinBox(this);
  slab_max_->setObjectName("forceSlabMax");
  for (QDoubleSpinBox* box : {slab_min_, slab_max_}) {
    box->setRange(-1000, 1000);
    box->setDecimals(1);
    box->setSuffix(tr(" mm"));
    box->setToolTip(tr("Only chains whose contact lies between these heights (equal: no limit)"));
    connect(box, &QDoubleSpinBox::valueChanged, this, [this] { Q_EMIT changed(); });
  }
  auto* slab = new QHBoxLayout;
  slab->addWidget(slab_min_);
  slab->addWidget(new QLabel(tr("to"), this));
  slab->addWidget(slab_max_);
  form->addRow(tr("Heights"), slab);

  for (QComboBox* box : {colouring_, colour_map_, removed_}) {
    connect(box, &QComboBox::currentIndexChanged, this, [this] { Q_EMIT changed(); });
  }
  for (QCheckBox* box : {simulated_, grains_, cull_, container_, tunnels_, chains_}) {
    connect(box, &QCheckBox::toggled, this, [this] { Q_EMIT changed(); });
  }
  for (QSlider* slider : {opacity_, threshold_}) {
    connect(slider, &QSlider::valueChanged, this, [this] { Q_EMIT changed(); });
  }
  connect(region_, &QDoubleSpinBox::valueChanged, this, [this] { Q_EMIT changed(); });
}

scene::ExplorerSettings DisplayPanel::settings(int scan) const {
  scene::ExplorerSettings s;
  s.scan = scan;
  s.colouring = static_cast<scene::GrainColouring>(colouring_->currentData().toInt());
  s.colour_map = colour_map_->currentText().toStdString();
  s.removed = static_cast<scene::RemovedGrains>(removed_->currentData().toInt());
  s.simulated_poses = simulated_->isChecked();
  s.show_grains = grains_->isChecked();
  s.grain_opacity = opacity_->value() / 100.0;
  s.cull_hidden = cull_->isChecked();
  s.show_container = container_->isChecked();
  s.show_tunnels = tunnels_->isChecked();
  s.show_force_chains = chains_->isChecked();
  s.force_threshold = threshold_->value() / 100.0;
  s.force_region_mm = region_->value();
  s.force_slab_min_mm = slab_min_->value();
  s.force_slab_max_mm = slab_max_->value();
  return s;
}

void DisplayPanel::show_settings(const scene::ExplorerSettings& s) {
  const QSignalBlocker b0(colouring_), b1(colour_map_), b2(removed_), b3(simulated_), b4(grains_),
      b5(opacity_), b6(container_), b7(tunnels_), b9(chains_), b10(threshold_), b11(region_),
      b12(cull_), b13(slab_min_), b14(slab_max_);
  colouring_->setCurrentIndex(colouring_->findData(static_cast<int>(s.colouring)));
  colour_map_->setCurrentText(QString::fromStdString(s.colour_map));
  removed_->setCurrentIndex(removed_->findData(static_cast<int>(s.removed)));
  simulated_->setChecked(s.simulated_poses);
  grains_->setChecked(s.show_grains);
  opacity_->setValue(static_cast<int>(s.grain_opacity * 100 + 0.5));
  cull_->setChecked(s.cull_hidden);
  container_->setChecked(s.show_container);
  tunnels_->setChecked(s.show_tunnels);
  chains_->setChecked(s.show_force_chains);
  threshold_->setValue(static_cast<int>(s.force_threshold * 100 + 0.5));
  region_->setValue(s.force_region_mm);
  slab_min_->setValue(s.force_slab_min_mm);
  slab_max_->setValue(s.force_slab_max_mm);
}

}  // namespace burrow::ui
