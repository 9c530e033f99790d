#include "burrow/ui/movie_export_dialog.h"

#include <QComboBox>
#include <QDialogButtonBox>
#include <QDir>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLineEdit>
#include <QPushButton>
#include <QSpinBox>
#include <QVBoxLayout>

namespace burrow::ui {

namespace {

struct SizePreset {
  const char* label;
  int width, height;
};
constexpr SizePreset sizes[] = {{"640 × 360", 640, 360},
                                {"960 × 540", 960, 540},
                                {"720p (1280 × 720)", 1280, 720},
                                {"1080p (1920 × 1080)", 1920, 1080},
                                {"4K (3840 × 2160)", 3840, 2160}};

}  // namespace

MovieExportDialog::MovieExportDialog(const Project& project, const QString& project_path,
                                     QWidget* parent)
    : QDialog(parent) {
  setWindowTitle(tr("Export Movie"));
  auto* form = new QFormLayout;
  kind_ = new QComboBox(this);
  kind_->setObjectName("movieKind");
  for (const scene::MovieKind k : scene::movie_kinds()) {
    kind_->addItem(QString::fromStdString(std::string(scene::movie_kind_name(k))),
                   static_cast<int>(k));
  }
  kind_->setCurrentText(project.tunnels.empty() ? "orbit" : "cross-sections");
  form->addRow(tr("Movie"), kind_);
  size_ = new QComboBox(this);
  for (const auto& s : sizes) {
    size_->addItem(tr(s.label));
  }
  size_->setCurrentIndex(2);
  form->addRow(tr("Size"), size_);
  fps_ = new QSpinBox(this);
  fps_->setRange(1, 120);
  fps_->setValue(24);
  fps_->setSuffix(tr(" frames/s"));
  form->addRow(tr("Rate"), fps_);
  duration_ = new QDoubleSpinBox(this);
  duration_->setRange(0, 3600);
  duration_->setDecimals(1);
  duration_->setSuffix(tr(" s"));
  duration_->setSpecialValueText(tr("natural length"));
  form->addRow(tr("Duration"), duration_);
  tunnel_ = new QComboBox(this);
  tunnel_->addItem(tr("the longest"), -1);
  for (const Tunnel& t : project.tunnels) {
    tunnel_->addItem(tr("tunnel %1").arg(t.id), t.id);
  }
  form->addRow(tr("Tunnel"), tunnel_);
  colour_map_ = new QComboBox(this);
  colour_map_->addItems({"viridis", "inferno", "coolwarm", "grey"});
  form->addRow(tr("Colour map"), colour_map_);
  format_ = new QComboBox(this);
  format_->setObjectName("movieFormat");
  format_->addItem(tr("MP4 (H.264)"), static_cast<int>(scene::MovieFormat::mp4));
  format_->addItem(tr("WebM (VP9)"), static_cast<int>(scene::MovieFormat::webm));
  format_->addItem(tr("GIF"), static_cast<int>(scene::MovieFormat::gif));
  format_->addItem(tr("Ogg Theora"), static_cast<int>(scene::MovieFormat::ogv));
  format_->addItem(tr("PNG frames (a folder)"), static_cast<int>(scene::MovieFormat::png));
  form->addRow(tr("Format"), format_);
  path_ = new QLineEdit(this);
  path_->setObjectName("moviePath");
  const QFileInfo info(project_path);
  const QString folder = project_path.isEmpty() ? QDir::homePath() : info.absolutePath();
  path_->setText(QDir(folder).filePath(
      (info.completeBaseName().isEmpty() ? QString("burrow") : info.completeBaseName()) + "-" +
      kind_->currentText() + ".mp4"));
  auto* browse = new QPushButton(tr("Choose…"), this);
  auto* row = new QHBoxLayout;
  row->addWidget(path_, 1);
  row->addWidget(browse);
  form->addRow(tr("File"), row);
  auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, this);
  buttons->button(QDialogButtonBox::Ok)->setText(tr("Render"));
  auto* layout = new QVBoxLayout(this);
  layout->addLayout(form);
  layout->addWidget(buttons);
  connect(buttons, &QDialogButtonBox::accepted, this, &QDialog::accept);
  connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
  connect(browse, &QPushButton::clicked, this, &MovieExportDialog::choose_file);
  connect(format_, &QComboBox::currentIndexChanged, this, &MovieExportDialog::sync_extension);
  connect(kind_, &QComboBox::currentIndexChanged, this, &MovieExportDialog::sync_extension);
}

void MovieExportDialog::sync_extension() {
  // Keep the file name in step with the kind and the format the user picked.
  const QFileInfo info(path_->text());
  QString base = info.completeBaseName();
  for (const scene::MovieKind k : scene::movie_kinds()) {
    const QString suffix = "-" + QString::fromStdString(std::string(scene::movie_kind_name(k)));
    if (base.endsWith(suffix)) {
      base.chop(suffix.size());
      base += "-" + kind_->currentText();
      break;
    }
  }
  const auto format = static_cast<scene::MovieFormat>(format_->currentData().toInt());
  const QString extension =
      format == scene::MovieFormat::png
          ? QString()
          : "." + QString::fromStdString(std::string(scene::movie_format_name(format)));
  path_->setText(QDir(info.absolutePath()).filePath(base + extension));
}

void MovieExportDialog::choose_file() {
  const auto format = static_cast<scene::MovieFormat>(format_->currentData().toInt());
  const QString chosen =
      format == scene::MovieFormat::png
          ? QFileDialog::getExistingDirectory(this, tr("Folder for the frames"))
          : QFileDialog::getSaveFileName(this, tr("Export movie"), path_->text());
  if (!chosen.isEmpty()) {
    path_->setText(chosen);
  }
}

MovieExportRequest MovieExportDialog::request() const {
  MovieExportRequest r;
  r.kind = static_cast<scene::MovieKind>(kind_->currentData().toInt());
  const SizePreset& s = sizes[std::max(0, size_->currentIndex())];
  r.options.width = s.width;
  r.options.height = s.height;
  r.options.fps = fps_->value();
  r.options.duration_s = duration_->value();
  r.options.tunnel_id = tunnel_->currentData().toInt();
  r.options.colour_map = colour_map_->currentText().toStdString();
  r.format = static_cast<scene::MovieFormat>(format_->currentData().toInt());
  r.path = path_->text();
  return r;
}

}  // namespace burrow::ui
