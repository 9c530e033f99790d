#include "burrow/ui/main_window.h"

#include <vtkActor.h>
#include <QApplication>
#include <QCloseEvent>
#include <QDockWidget>
#include <QDragEnterEvent>
#include <QFileDialog>
#include <QFileInfo>
#include <QHeaderView>
#include <QInputDialog>
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QMimeData>
#include <QProgressBar>
#include <QSettings>
#include <QStatusBar>
#include <QToolButton>
#include <QTreeWidget>
#include <QUndoCommand>
#include <QUndoStack>
#include <cstdio>

#include "burrow/avatar/surface_mesh.h"
#include "burrow/dem/simulate_stage.h"
#include "burrow/error.h"
#include "burrow/io/atomic_file.h"
#include "burrow/io/grain_csv.h"
#include "burrow/io/lsdem_morphology.h"
#include "burrow/io/mesh_io.h"
#include "burrow/io/project_file.h"
#include "burrow/io/vdb_export.h"
#include "burrow/io/volume_io.h"
#include "burrow/scene/movie_writer.h"
#include "burrow/scene/movies.h"
#include "burrow/scene/project_scene.h"
#include "burrow/segment/grain_stage.h"
#include "burrow/track/track_stage.h"
#include "burrow/tunnel/tunnels.h"
#include "burrow/ui/job_runner.h"
#include "burrow/ui/movie_export_dialog.h"
#include "burrow/ui/vtk_view.h"
#include "burrow/version.h"

namespace burrow::ui {

namespace {
constexpr int max_recent_files = 8;
const char* const recent_key = "recentFiles";
}  // namespace

/// An edit is a value: the name before and after.
class RenameProjectCommand : public QUndoCommand {
 public:
  RenameProjectCommand(MainWindow* window, QString before, QString after)
      : QUndoCommand(QObject::tr("Rename project")),
        window_(window),
        before_(std::move(before)),
        after_(std::move(after)) {}
  void undo() override { window_->apply_name(before_); }
  void redo() override { window_->apply_name(after_); }

 private:
  MainWindow* window_;
  QString before_;
  QString after_;
};

/// A stage's result as an edit: the whole project before and after (shared, not copied).
class ReplaceProjectCommand : public QUndoCommand {
 public:
  ReplaceProjectCommand(MainWindow* window, const QString& text, std::shared_ptr<Project> before,
                        std::shared_ptr<Project> after)
      : QUndoCommand(text), window_(window), before_(std::move(before)), after_(std::move(after)) {}
  void undo() override { window_->apply_project(before_); }
  void redo() override { window_->apply_project(after_); }

 private:
  MainWindow* window_;
  std::shared_ptr<Project> before_, after_;
};

MainWindow::MainWindow(QWidget* parent)
    : QMainWindow(parent), project_(std::make_shared<Project>()) {
  setObjectName("MainWindow");
  setAcceptDrops(true);
  resize(1280, 800);

  view_ = new VtkView(this);
  view_->setObjectName("view3d");
  setCentralWidget(view_);
  scene_ = std::make_unique<scene::ProjectScene>(view_->renderer());

  tree_ = new QTreeWidget(this);
  tree_->setObjectName("projectTree");
  tree_->setColumnCount(2);
  tree_->setHeaderLabels({tr("Item"), tr("Value")});
  tree_->header()->setSectionResizeMode(0, QHeaderView::ResizeToContents);
  auto* dock = new QDockWidget(tr("Project"), this);
  dock->setObjectName("projectDock");
  dock->setWidget(tree_);
  addDockWidget(Qt::LeftDockWidgetArea, dock);

  jobs_ = new JobRunner(this);
  undo_ = new QUndoStack(this);
  connect(undo_, &QUndoStack::cleanChanged, this, [this] { refresh_title(); });

  build_menus();
  menuBar()->findChild<QMenu*>("viewMenu")->addAction(dock->toggleViewAction());
  build_status_bar();
  refresh_views();
  refresh_title();
}

MainWindow::~MainWindow() {
  jobs_->cancel();
  jobs_->wait_for_idle();
}

void MainWindow::build_menus() {
  QMenu* file = menuBar()->addMenu(tr("&File"));
  QAction* open = file->addAction(tr("&Open…"), this, [this] {
    const QString path = QFileDialog::getOpenFileName(
        this, tr("Open project"), {}, tr("Burrow projects (*.burrow);;All files (*)"));
    if (!path.isEmpty()) {
      open_project(path);
    }
  });
  open->setShortcut(QKeySequence::Open);
  recent_menu_ = file->addMenu(tr("Open &Recent"));
  file->addAction(tr("Se&gment Scan…"), this, [this] {
    const QString scan = QFileDialog::getOpenFileName(
        this, tr("Segment a scan"), {},
        tr("Scans (*.tif *.tiff *.h5 *.hdf5 *.raw *.json);;All files (*)"));
    if (scan.isEmpty())
      return;
    bool ok = false;
    const double voxel = QInputDialog::getDouble(
        this, tr("Voxel size"), tr("Voxel size in mm (0: from the file's metadata):"), 0, 0, 100, 4,
        &ok);
    if (ok)
      segment_scan(scan, voxel);
  });
  QMenu* export_menu = file->addMenu(tr("&Export"));
  const struct {
    const char* label;
    const char* filter;
    ExportFormat format;
  } exports[] = {
      {"Grain Table (CSV)…", "CSV (*.csv)", ExportFormat::grains_csv},
      {"Contacts (CSV)…", "CSV (*.csv)", ExportFormat::contacts_csv},
      {"Avatar Surfaces (STL)…", "STL (*.stl)", ExportFormat::stl},
      {"Avatar Surfaces (VTP)…", "VTK PolyData (*.vtp)", ExportFormat::vtp},
      {"Avatars (OpenVDB)…", "OpenVDB (*.vdb)", ExportFormat::vdb},
      {"Avatars (LS-DEM Morphologies)…", "", ExportFormat::lsdem},
  };
  for (const auto& e : exports) {
    const QString label = tr(e.label), filter = tr(e.filter);
    const ExportFormat format = e.format;
    export_menu->addAction(label, this, [this, label, filter, format] {
      const QString path = format == ExportFormat::lsdem
                               ? QFileDialog::getExistingDirectory(this, label)
                               : QFileDialog::getSaveFileName(this, label, {}, filter);
      if (!path.isEmpty())
        export_project(format, path);
    });
  }
  export_menu->addSeparator();
  export_menu->addAction(tr("&Movie…"), this, [this] {
    if (project_->grains.size() == 0) {
      report_error(tr("The project has no grains to render (open or segment one first)."));
      return;
    }
    MovieExportDialog dialog(*project_, path_, this);
    if (dialog.exec() == QDialog::Accepted) {
      export_movie(dialog.request());
    }
  });
  save_action_ = file->addAction(tr("&Save"), this, [this] { save_project(); });
  save_action_->setShortcut(QKeySequence::Save);
  save_as_action_ = file->addAction(tr("Save &As…"), this, [this] {
    const QString path = QFileDialog::getSaveFileName(this, tr("Save project as"), path_,
                                                      tr("Burrow projects (*.burrow)"));
    if (!path.isEmpty()) {
      save_project(path.endsWith(".burrow") ? path : path + ".burrow");
    }
  });
  save_as_action_->setShortcut(QKeySequence::SaveAs);
  file->addSeparator();
  QAction* quit = file->addAction(tr("&Quit"), this, &QWidget::close);
  quit->setShortcut(QKeySequence::Quit);

  QMenu* edit = menuBar()->addMenu(tr("&Edit"));
  QAction* undo = undo_->createUndoAction(this, tr("&Undo"));
  undo->setShortcut(QKeySequence::Undo);
  QAction* redo = undo_->createRedoAction(this, tr("&Redo"));
  redo->setShortcut(QKeySequence::Redo);
  edit->addAction(undo);
  edit->addAction(redo);
  edit->addSeparator();
  edit->addAction(tr("Re&name Project…"), this, [this] {
    bool ok = false;
    const QString name =
        QInputDialog::getText(this, tr("Rename project"), tr("Name:"), QLineEdit::Normal,
                              QString::fromStdString(project_->name), &ok);
    if (ok && !name.isEmpty()) {
      rename_project(name);
    }
  });

  QMenu* analysis = menuBar()->addMenu(tr("&Analysis"));
  analysis->setObjectName("analysisMenu");
  analysis->addAction(tr("&Track Frames…"), this, [this] {
    const QString folder =
        QFileDialog::getExistingDirectory(this, tr("Folder of low-resolution frames"));
    if (folder.isEmpty())
      return;
    bool ok = false;
    const double voxel = QInputDialog::getDouble(
        this, tr("Voxel size"), tr("Frame voxel size in mm (0: from the files' metadata):"), 0, 0,
        100, 4, &ok);
    if (ok)
      track_frames(folder, voxel);
  });
  analysis->addAction(tr("Find T&unnels"), this, [this] { find_tunnels(); });
  analysis->addAction(tr("&Simulate Excavation"), this, [this] { simulate_excavation(); });

  QMenu* view = menuBar()->addMenu(tr("&View"));
  view->setObjectName("viewMenu");
  QAction* reset = view->addAction(tr("&Reset Camera"), this, [this] { view_->reset_camera(); });
  reset->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_R));
  container_action_ = view->addAction(tr("Show &Container"));
  container_action_->setCheckable(true);
  container_action_->setChecked(true);
  connect(container_action_, &QAction::toggled, this, [this](bool on) {
    if (scene_->container_actor() != nullptr) {
      scene_->container_actor()->SetVisibility(on);
      view_->request_render();
    }
  });
  view->addSeparator();

  QMenu* help = menuBar()->addMenu(tr("&Help"));
  help->addAction(tr("&About Burrow"), this, [this] {
    QMessageBox::about(
        this, tr("About Burrow"),
        tr("<h3>Burrow %1</h3><p>Grain-resolved mechanics of ant tunnelling from time-lapse "
           "X-ray CT: segmentation, removal tracking, tunnel morphology and LS-DEM.</p>"
           "<p>Reproduces Buarque de Macedo et al., <i>Unearthing real time 3D ant tunneling "
           "mechanics</i>, PNAS 118 (36), 2021.</p><p>Project schema %2.</p>")
            .arg(version_string)
            .arg(io::project_schema_version));
  });
  refresh_recent_menu();
}

void MainWindow::build_status_bar() {
  status_text_ = new QLabel(tr("Ready"), this);
  progress_bar_ = new QProgressBar(this);
  progress_bar_->setRange(0, 1000);
  progress_bar_->setMaximumWidth(240);
  progress_bar_->setVisible(false);
  cancel_button_ = new QToolButton(this);
  cancel_button_->setText(tr("Cancel"));
  cancel_button_->setToolTip(tr("Stop the running job; the project stays as it was"));
  cancel_button_->setVisible(false);
  statusBar()->addWidget(status_text_, 1);
  statusBar()->addPermanentWidget(progress_bar_);
  statusBar()->addPermanentWidget(cancel_button_);
  connect(cancel_button_, &QToolButton::clicked, jobs_, &JobRunner::cancel);
  connect(jobs_, &JobRunner::started, this, [this](const QString& name) {
    status_text_->setText(name + "…");
    progress_bar_->setValue(0);
    progress_bar_->setVisible(true);
    cancel_button_->setVisible(true);
    save_action_->setEnabled(false);
    save_as_action_->setEnabled(false);
  });
  connect(jobs_, &JobRunner::progressed, this,
          [this](double fraction, const QString& step, const QString& detail) {
            progress_bar_->setValue(static_cast<int>(fraction * 1000));
            status_text_->setText(detail.isEmpty() ? step : step + ": " + detail);
          });
  connect(jobs_, &JobRunner::finished, this, &MainWindow::on_job_finished);
}

void MainWindow::on_job_finished(const QString& name, bool ok, bool cancelled,
                                 const QString& message) {
  progress_bar_->setVisible(false);
  cancel_button_->setVisible(false);
  save_action_->setEnabled(true);
  save_as_action_->setEnabled(true);
  if (cancelled) {
    status_text_->setText(tr("%1 cancelled").arg(name));
  } else if (!ok) {
    status_text_->setText(tr("%1 failed").arg(name));
    report_error(message);
  } else {
    status_text_->setText(tr("%1 done").arg(name));
  }
}

void MainWindow::report_error(const QString& message) {
  std::fprintf(stderr, "burrow: error: %s\n", message.toLocal8Bit().constData());
  Q_EMIT error_reported(message);
  if (interactive_) {
    QMessageBox::critical(this, tr("Burrow"), message);
  }
}

void MainWindow::open_project(const QString& path) {
  auto loaded = std::make_shared<Project>();
  const std::string file = path.toStdString();
  jobs_->start(
      tr("Opening %1").arg(QFileInfo(path).fileName()),
      [loaded, file](Progress progress) { *loaded = io::load_project(file, progress); },
      [this, loaded, path] {
        set_project(std::move(*loaded), path);
        undo_->clear();
        undo_->setClean();
        remember_recent(path);
        refresh_title();
      });
}

void MainWindow::segment_scan(const QString& scan_path, double voxel_size_mm) {
  auto result = std::make_shared<Project>();
  const std::string file = scan_path.toStdString();
  const Parameters parameters = project_->parameters;
  jobs_->start(
      tr("Segmenting %1").arg(QFileInfo(scan_path).fileName()),
      [result, file, voxel_size_mm, parameters](Progress progress) {
        io::ReadOptions read;
        if (voxel_size_mm > 0)
          read.voxel_size_mm = voxel_size_mm;
        const Volume scan = io::read_volume(file, read, progress.sub_range(0, 0.1));
        segment::GrainStageResult stage =
            segment::run_grain_stage(scan, parameters, {}, {}, progress.sub_range(0.1, 1.0));
        *result = segment::make_segmented_project(std::move(stage), scan, file, parameters, {});
      },
      [this, result] {
        set_project(std::move(*result), {});
        undo_->clear();
        refresh_title();
      });
}

void MainWindow::track_frames(const QString& frames, double voxel_size_mm) {
  std::shared_ptr<Project> before = project_;
  auto after = std::make_shared<Project>();
  const std::string pattern = frames.toStdString();
  jobs_->start(
      tr("Tracking %1").arg(QFileInfo(frames).fileName()),
      [before, after, pattern, voxel_size_mm](Progress progress) {
        const track::FrameSeries series = track::find_frames(pattern);
        track::TrackOptions options;
        if (voxel_size_mm > 0)
          options.voxel_size_mm = voxel_size_mm;
        track::TrackResult result =
            track::run_track_stage(*before, series, before->parameters, options, progress);
        *after = *before;
        track::apply_track_result(*after, std::move(result), before->parameters);
      },
      [this, before, after] {
        undo_->push(new ReplaceProjectCommand(this, tr("Track frames"), before, after));
      });
}

void MainWindow::find_tunnels() {
  std::shared_ptr<Project> before = project_;
  auto after = std::make_shared<Project>();
  jobs_->start(
      tr("Finding tunnels"),
      [before, after](Progress progress) {
        if (before->provenance_of("track") == nullptr)
          throw ParameterError(
              "the project has no removal data: track frames (or import removals) first");
        progress.begin_step("finding tunnels");
        *after = *before;
        after->tunnels =
            tunnel::detect_tunnels(after->grains, after->excavation, after->parameters.tunnel);
        after->set_provenance(make_provenance("tunnels", after->parameters, {"stage:track"}));
        progress.update(1.0);
      },
      [this, before, after] {
        undo_->push(new ReplaceProjectCommand(this, tr("Find tunnels"), before, after));
      });
}

void MainWindow::simulate_excavation() {
  std::shared_ptr<Project> before = project_;
  auto after = std::make_shared<Project>();
  jobs_->start(
      tr("Simulating the excavation"),
      [before, after](Progress progress) {
        // No checkpoint: the app's run is cancelled with the job and leaves the project as
        // it was; resumable runs are the command line's (burrow-cli simulate).
        dem::SimulateResult result =
            dem::run_simulate_stage(*before, before->parameters, {}, progress);
        *after = *before;
        dem::apply_simulate_result(*after, std::move(result), before->parameters);
      },
      [this, before, after] {
        undo_->push(new ReplaceProjectCommand(this, tr("Simulate excavation"), before, after));
      });
}

void MainWindow::apply_project(std::shared_ptr<Project> project) {
  project_ = std::move(project);
  scene_->show(*project_);
  if (container_action_ != nullptr && scene_->container_actor() != nullptr) {
    scene_->container_actor()->SetVisibility(container_action_->isChecked());
  }
  view_->request_render();
  refresh_views();
  refresh_title();
  Q_EMIT project_changed();
}

void MainWindow::export_project(ExportFormat format, const QString& path) {
  std::shared_ptr<const Project> snapshot = project_;
  const std::string target = path.toStdString();
  jobs_->start(
      tr("Exporting %1").arg(QFileInfo(path).fileName()),
      [snapshot, target, format](Progress progress) {
        const Project& p = *snapshot;
        const bool needs_avatars =
            format != ExportFormat::grains_csv && format != ExportFormat::contacts_csv;
        if (needs_avatars && p.avatars.size() == 0)
          throw FileError("the project has no avatars to export (segment a scan first)");
        switch (format) {
          case ExportFormat::grains_csv:
            io::write_file_atomically(target, io::grains_csv(p));
            break;
          case ExportFormat::contacts_csv:
            io::write_file_atomically(target, io::contacts_csv(p.contacts));
            break;
          case ExportFormat::stl:
            io::write_stl(avatar::avatar_surfaces(p.avatars, 2), target);
            break;
          case ExportFormat::vtp:
            io::write_vtp(avatar::avatar_surfaces(p.avatars, 2), target);
            break;
          case ExportFormat::vdb:
            io::write_vdb(p.avatars, target, progress);
            break;
          case ExportFormat::lsdem:
            io::write_lsdem_morphologies(p.avatars, target,
                                         p.scans.empty() ? p.avatars.grid_spacing.front()
                                                         : p.scans.front().volume.spacing[0],
                                         progress);
            break;
        }
      },
      [] {});
}

void MainWindow::export_movie(const MovieExportRequest& request) {
  // A copy: edits (and their undo) stay possible while a long render runs.
  auto snapshot = std::make_shared<const Project>(*project_);
  const bool started = jobs_->start(
      tr("Rendering %1").arg(QFileInfo(request.path).fileName()),
      [snapshot, request](Progress progress) {
        // Off screen on this worker thread, on its own X connection: the view keeps drawing.
        scene::MovieWriter writer(request.path.toStdString(), request.format, request.options.width,
                                  request.options.height, request.options.fps);
        scene::render_movie(
            *snapshot, request.kind, request.options,
            [&writer](std::span<const std::uint8_t> rgb) { writer.add_frame(rgb); }, progress);
        writer.finish();
      },
      [] {});
  if (!started) {
    report_error(tr("Another job is running; export the movie when it has finished."));
  }
}

void MainWindow::save_project(const QString& path) {
  const QString target = path.isEmpty() ? path_ : path;
  if (target.isEmpty()) {
    save_as_action_->trigger();
    return;
  }
  // Edits are disabled while a job runs, so the worker may read the project in place.
  std::shared_ptr<const Project> snapshot = project_;
  const std::string file = target.toStdString();
  jobs_->start(
      tr("Saving %1").arg(QFileInfo(target).fileName()),
      [snapshot, file](Progress progress) { io::save_project(*snapshot, file, progress); },
      [this, target] {
        path_ = target;
        undo_->setClean();
        remember_recent(target);
        refresh_title();
      });
}

void MainWindow::set_project(Project project, const QString& path) {
  path_ = path;
  apply_project(std::make_shared<Project>(std::move(project)));
}

void MainWindow::rename_project(const QString& name) {
  if (jobs_->busy() || name == QString::fromStdString(project_->name)) {
    return;
  }
  undo_->push(new RenameProjectCommand(this, QString::fromStdString(project_->name), name));
}

void MainWindow::apply_name(const QString& name) {
  project_->name = name.toStdString();
  refresh_views();
  refresh_title();
}

void MainWindow::refresh_views() {
  tree_->clear();
  const Project& p = *project_;
  auto* root = new QTreeWidgetItem(
      tree_,
      {QString::fromStdString(p.name.empty() ? "(unnamed)" : p.name), QFileInfo(path_).fileName()});
  auto add = [](QTreeWidgetItem* parent, const QString& key, const QString& value) {
    return new QTreeWidgetItem(parent, {key, value});
  };
  auto* scans = add(root, tr("Scans"), QString::number(p.scans.size()));
  for (const Scan& s : p.scans) {
    const auto& d = s.volume.dims;
    add(scans, QString::fromStdString(s.name),
        QStringLiteral("%1×%2×%3, %4 mm")
            .arg(d[0])
            .arg(d[1])
            .arg(d[2])
            .arg(s.volume.spacing[0] * 1e3));
  }
  add(root, tr("Grains"), QString::number(p.grains.size()));
  add(root, tr("Contacts"), QString::number(p.contacts.size()));
  add(root, tr("Avatars"), tr("%1 (%2 nodes)").arg(p.avatars.size()).arg(p.avatars.nodes.size()));
  std::size_t removed = 0;
  for (auto r : p.excavation.removal_frame) {
    removed += r != Excavation::never_removed ? 1 : 0;
  }
  add(root, tr("Excavation"),
      tr("%1 frames, %2 grains removed").arg(p.excavation.frame_indices.size()).arg(removed));
  add(root, tr("Tunnels"), QString::number(p.tunnels.size()));
  add(root, tr("Simulation frames"), QString::number(p.simulation_frames.size()));
  if (p.container.defined()) {
    add(root, tr("Container"),
        tr("frustum r %1–%2 mm, h %3 mm")
            .arg(p.container.bottom_radius * 1e3)
            .arg(p.container.top_radius * 1e3)
            .arg(p.container.height * 1e3));
  }
  auto* stages = add(root, tr("Stages run"), QString::number(p.provenance.size()));
  for (const Provenance& s : p.provenance) {
    add(stages, QString::fromStdString(s.stage),
        QStringLiteral("Burrow %1, %2")
            .arg(QString::fromStdString(s.software_version),
                 QString::fromStdString(s.created_utc)));
  }
  tree_->expandItem(root);
}

void MainWindow::refresh_title() {
  const QString name = path_.isEmpty() ? tr("untitled") : QFileInfo(path_).fileName();
  setWindowTitle(QStringLiteral("%1[*] — Burrow").arg(name));
  setWindowModified(!undo_->isClean());
}

void MainWindow::remember_recent(const QString& path) {
  QSettings settings;
  QStringList recent = settings.value(recent_key).toStringList();
  const QString absolute = QFileInfo(path).absoluteFilePath();
  recent.removeAll(absolute);
  recent.prepend(absolute);
  while (recent.size() > max_recent_files) {
    recent.removeLast();
  }
  settings.setValue(recent_key, recent);
  refresh_recent_menu();
}

void MainWindow::refresh_recent_menu() {
  recent_menu_->clear();
  const QStringList recent = QSettings().value(recent_key).toStringList();
  for (const QString& path : recent) {
    recent_menu_->addAction(path, this, [this, path] { open_project(path); });
  }
  recent_menu_->setEnabled(!recent.isEmpty());
}

void MainWindow::dragEnterEvent(QDragEnterEvent* event) {
  for (const QUrl& url : event->mimeData()->urls()) {
    if (url.isLocalFile() && url.toLocalFile().endsWith(".burrow")) {
      event->acceptProposedAction();
      return;
    }
  }
}

void MainWindow::dropEvent(QDropEvent* event) {
  for (const QUrl& url : event->mimeData()->urls()) {
    if (url.isLocalFile() && url.toLocalFile().endsWith(".burrow")) {
      open_project(url.toLocalFile());
      event->acceptProposedAction();
      return;
    }
  }
}

void MainWindow::closeEvent(QCloseEvent* event) {
  if (interactive_ && !undo_->isClean()) {
    const auto answer = QMessageBox::question(
        this, tr("Burrow"), tr("The project has unsaved changes. Quit without saving?"),
        QMessageBox::Discard | QMessageBox::Cancel, QMessageBox::Cancel);
    if (answer != QMessageBox::Discard) {
      event->ignore();
      return;
    }
  }
  jobs_->cancel();
  jobs_->wait_for_idle();
  event->accept();
}

}  // namespace burrow::ui
