#pragma once
// File ▸ Export ▸ Movie…: the options of `burrow-cli render` in a form (kind, size, rate,
// duration, scans, tunnel, colour map, format, file). MainWindow::export_movie renders it.

#include <QDialog>
#include <QString>

#include "burrow/scene/movie_writer.h"
#include "burrow/scene/movies.h"

class QComboBox;
class QDoubleSpinBox;
class QLineEdit;
class QSpinBox;

namespace burrow::ui {

struct MovieExportRequest {
  scene::MovieKind kind = scene::MovieKind::orbit;
  scene::RenderOptions options;
  scene::MovieFormat format = scene::MovieFormat::mp4;
  QString path;  ///< a file, or a folder for PNG frames
};

class MovieExportDialog : public QDialog {
  Q_OBJECT
 public:
  /// `project` decides the defaults (the tunnel list, the file name beside the project).
  MovieExportDialog(const Project& project, const QString& project_path, QWidget* parent = nullptr);
  [[nodiscard]] MovieExportRequest request() const;

 private:
  void choose_file();
  void sync_extension();

  QComboBox* kind_{nullptr};
  QComboBox* size_{nullptr};
  QSpinBox* fps_{nullptr};
  QDoubleSpinBox* duration_{nullptr};
  QComboBox* tunnel_{nullptr};
  QComboBox* colour_map_{nullptr};
  QComboBox* format_{nullptr};
  QLineEdit* path_{nullptr};
};

}  // namespace burrow::ui
