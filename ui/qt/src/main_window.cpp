#include "burrow/ui/main_window.h"

#include <vtkActor.h>
#include <vtkRenderer.h>
#include <QActionGroup>
#include <QApplication>
#include <QBuffer>
#include <QCloseEvent>
#include <QDir>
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
#include <QMouseEvent>
#include <QPlainTextEdit>
#include <QProgressBar>
#include <QSettings>
#include <QStandardPaths>
#include <QStatusBar>
#include <QTime>
#include <QTimer>
#include <QToolButton>
#include <QTreeWidget>
#include <QUndoCommand>
#include <QUndoStack>
#include <QVBoxLayout>
#include <cstdio>

#include "burrow/avatar/surface_mesh.h"
#include "burrow/dem/simulate_stage.h"
#include "burrow/error.h"
#include "burrow/io/atomic_file.h"
#include "burrow/io/grain_csv.h"
#include "burrow/io/lsdem_morphology.h"
#include "burrow/io/mesh_io.h"
#include "burrow/io/project_file.h"
#include "burrow/io/scan_files.h"
#include "burrow/io/scan_slabs.h"
#include "burrow/io/tunnel_export.h"
#include "burrow/io/vdb_export.h"
#include "burrow/io/volume_io.h"
#include "burrow/model/porosity_queries.h"
#include "burrow/params/parameters_io.h"
#include "burrow/scene/explorer_scene.h"
#include "burrow/scene/grain_meshes.h"
#include "burrow/scene/movie_writer.h"
#include "burrow/scene/movies.h"
#include "burrow/segment/grain_stage.h"
#include "burrow/track/track_stage.h"
#include "burrow/tunnel/knot_edit.h"
#include "burrow/tunnel/tunnels.h"
#include "burrow/ui/cross_section_view.h"
#include "burrow/ui/explorer_controls.h"
#include "burrow/ui/gui_mailbox.h"
#include "burrow/ui/job_runner.h"
#include "burrow/ui/movie_export_dialog.h"
#include "burrow/ui/parameters_dialog.h"
#include "burrow/ui/plots_panel.h"
#include "burrow/ui/slice_views.h"
#include "burrow/ui/tunnel_panel.h"
#include "burrow/ui/vtk_view.h"
#include "burrow/version.h"

namespace burrow::ui {

namespace {
constexpr int max_recent_files = 8;
const char* const recent_key = "recentFiles";
const char* const autosave_minutes_key = "autosaveMinutes";

bool same_grains(const std::vector<std::uint32_t>& ids, const Project& p) {
  return ids == p.grains.id;
}
}  // namespace

int mesh_detail_for(std::size_t grains, int preferred) {
  if (preferred >= 2 && preferred <= 8) {
    return preferred;
  }
  return grains <= 4000 ? 3 : 2;
}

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

/// A hand edit of one tunnel: the tunnel and the stages' provenance before and after, so
/// undo restores it exactly (derived samples included).
class TunnelEditCommand : public QUndoCommand {
 public:
  TunnelEditCommand(MainWindow* window, const QString& text, std::size_t index, Tunnel before,
                    Tunnel after, std::vector<Provenance> stages_before,
                    std::vector<Provenance> stages_after)
      : QUndoCommand(text),
        window_(window),
        index_(index),
        before_(std::move(before)),
        after_(std::move(after)),
        stages_before_(std::move(stages_before)),
        stages_after_(std::move(stages_after)) {}
  void undo() override { window_->apply_tunnel(index_, before_, stages_before_); }
  void redo() override { window_->apply_tunnel(index_, after_, stages_after_); }

 private:
  MainWindow* window_;
  std::size_t index_;
  Tunnel before_, after_;
  std::vector<Provenance> stages_before_, stages_after_;
};

/// New parameters for the stages run next: before and after.
class ParametersCommand : public QUndoCommand {
 public:
  ParametersCommand(MainWindow* window, Parameters before, Parameters after)
      : QUndoCommand(QObject::tr("Change parameters")),
        window_(window),
        before_(std::move(before)),
        after_(std::move(after)) {}
  void undo() override { window_->apply_parameters(before_); }
  void redo() override { window_->apply_parameters(after_); }

 private:
  MainWindow* window_;
  Parameters before_, after_;
};

MainWindow::MainWindow(QWidget* parent)
    : QMainWindow(parent), project_(std::make_shared<Project>()), mailbox_(new GuiMailbox(this)) {
  setObjectName("MainWindow");
  setAcceptDrops(true);
  resize(1280, 800);

  auto* centre = new QWidget(this);
  auto* centre_column = new QVBoxLayout(centre);
  centre_column->setContentsMargins(0, 0, 0, 0);
  centre_column->setSpacing(0);
  view_ = new VtkView(centre);
  view_->setObjectName("view3d");
  view_->setToolTip({});
  time_bar_ = new TimeBar(centre);
  centre_column->addWidget(view_, 1);
  centre_column->addWidget(time_bar_);
  setCentralWidget(centre);
  scene_ = std::make_unique<scene::ExplorerScene>(view_->renderer());
  view_->set_input_filter([this](QInputEvent* event) { return on_view_input(event); });

  jobs_ = new JobRunner(this);
  undo_ = new QUndoStack(this);
  connect(undo_, &QUndoStack::cleanChanged, this, [this] { refresh_title(); });

  build_docks();
  build_menus();
  build_status_bar();
  connect(time_bar_, &TimeBar::scan_changed, this, [this] {
    refresh_scene();
    if (section_dock_->isVisible()) {
      refresh_tunnel_views(false);
    }
  });
  connect(display_, &DisplayPanel::changed, this, [this] { refresh_scene(); });
  connect(tunnels_, &TunnelPanel::selection_changed, this, [this] {
    refresh_scene();
    refresh_tunnel_views(true);
  });
  connect(tunnels_, &TunnelPanel::edit_requested, this,
          [this](std::size_t t, const tunnel::KnotEdit& e) { edit_tunnel(t, e); });
  connect(slices_, &SliceViews::scan_requested, this, [this](int scan) { load_slices(scan); });
  connect(slices_dock_, &QDockWidget::visibilityChanged, this, [this](bool visible) {
    if (visible && slices_->shown_scan() < 0 && slices_->chosen_scan() >= 0 && !jobs_->busy()) {
      load_slices(slices_->chosen_scan());
    }
  });
  connect(section_dock_, &QDockWidget::visibilityChanged, this, [this](bool visible) {
    if (visible) {
      refresh_tunnel_views(false);
    }
  });

  // The panels as the user left them (the first run: the layout above).
  QSettings settings;
  restoreGeometry(settings.value("windowGeometry").toByteArray());
  restoreState(settings.value("windowState").toByteArray());

  mesh_detail_ = settings.value("meshDetail", 0).toInt();
  autosave_timer_ = new QTimer(this);
  const int minutes = QSettings().value(autosave_minutes_key, 2).toInt();
  autosave_timer_->setInterval(std::max(1, minutes) * 60 * 1000);
  connect(autosave_timer_, &QTimer::timeout, this, [this] { autosave(); });
  autosave_timer_->start();

  refresh_views();
  refresh_title();
}

void MainWindow::build_docks() {
  const auto add_dock = [this](const QString& title, const char* name, QWidget* widget,
                               Qt::DockWidgetArea area) {
    auto* dock = new QDockWidget(title, this);
    dock->setObjectName(name);
    dock->setWidget(widget);
    addDockWidget(area, dock);
    return dock;
  };
  tree_ = new QTreeWidget(this);
  tree_->setObjectName("projectTree");
  tree_->setColumnCount(2);
  tree_->setHeaderLabels({tr("Item"), tr("Value")});
  tree_->header()->setSectionResizeMode(0, QHeaderView::ResizeToContents);
  QDockWidget* project = add_dock(tr("Project"), "projectDock", tree_, Qt::LeftDockWidgetArea);
  selection_ = new QTreeWidget(this);
  selection_->setObjectName("selectionTree");
  selection_->setColumnCount(2);
  selection_->setHeaderLabels({tr("Grain"), tr("Value")});
  selection_->header()->setSectionResizeMode(0, QHeaderView::ResizeToContents);
  selection_->setToolTip(tr("Click a grain in the 3D view to see its properties"));
  QDockWidget* selection =
      add_dock(tr("Selection"), "selectionDock", selection_, Qt::LeftDockWidgetArea);
  splitDockWidget(project, selection, Qt::Vertical);

  display_ = new DisplayPanel(this);
  display_dock_ = add_dock(tr("Display"), "displayDock", display_, Qt::RightDockWidgetArea);
  tunnels_ = new TunnelPanel(this);
  tunnels_dock_ = add_dock(tr("Tunnels"), "tunnelsDock", tunnels_, Qt::RightDockWidgetArea);
  tabifyDockWidget(display_dock_, tunnels_dock_);
  display_dock_->raise();

  slices_ = new SliceViews(this);
  slices_dock_ = add_dock(tr("Slices"), "slicesDock", slices_, Qt::BottomDockWidgetArea);
  section_ = new CrossSectionView(this);
  section_dock_ =
      add_dock(tr("Cross Section"), "crossSectionDock", section_, Qt::BottomDockWidgetArea);
  plots_ = new PlotsPanel(this);
  plots_dock_ = add_dock(tr("Plots"), "plotsDock", plots_, Qt::BottomDockWidgetArea);
  log_ = new QPlainTextEdit(this);
  log_->setObjectName("logView");
  log_->setReadOnly(true);
  log_->setMaximumBlockCount(10000);
  log_->setToolTip(tr("What the jobs said: their warnings, figures and errors"));
  QDockWidget* log_dock = add_dock(tr("Log"), "logDock", log_, Qt::BottomDockWidgetArea);
  tabifyDockWidget(slices_dock_, section_dock_);
  tabifyDockWidget(section_dock_, plots_dock_);
  tabifyDockWidget(plots_dock_, log_dock);
  section_dock_->raise();
  resizeDocks({slices_dock_}, {260}, Qt::Vertical);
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
    if (!ok)
      return;
    const auto answer = QMessageBox::question(
        this, tr("Container"),
        tr("Find the container in the scan (a frustum or cylinder standing along z) and mask "
           "it out?\nNo: the whole volume is sand (a scan cropped to it)."));
    segment_scan(scan, voxel, answer == QMessageBox::Yes);
  });
  QMenu* export_menu = file->addMenu(tr("&Export"));
  const struct {
    const char* label;
    const char* filter;
    ExportFormat format;
  } exports[] = {
      {"Grain Table (CSV)…", "CSV (*.csv)", ExportFormat::grains_csv},
      {"Contacts (CSV)…", "CSV (*.csv)", ExportFormat::contacts_csv},
      {"Tunnel Tables (CSV, one per tunnel)…", "", ExportFormat::tunnels_csv},
      {"Tunnel Knots (JSON)…", "JSON (*.json)", ExportFormat::knots_json},
      {"Avatar Surfaces (STL)…", "STL (*.stl)", ExportFormat::stl},
      {"Avatar Surfaces (VTP)…", "VTK PolyData (*.vtp)", ExportFormat::vtp},
      {"Avatars (OpenVDB)…", "OpenVDB (*.vdb)", ExportFormat::vdb},
      {"Avatars (LS-DEM Morphologies)…", "", ExportFormat::lsdem},
  };
  for (const auto& e : exports) {
    const QString label = tr(e.label), filter = tr(e.filter);
    const ExportFormat format = e.format;
    export_menu->addAction(label, this, [this, label, filter, format] {
      const QString path = (format == ExportFormat::lsdem || format == ExportFormat::tunnels_csv)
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
  QAction* parameters = analysis->addAction(tr("&Parameters…"), this, [this] {
    ParametersDialog dialog(project_->parameters, this);
    if (dialog.exec() == QDialog::Accepted) {
      set_parameters(dialog.parameters());
    }
  });
  parameters->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_P));
  parameters->setToolTip(tr("The parameters every stage runs with, with units and defaults"));
  analysis->addSeparator();
  analysis->addAction(tr("Find T&unnels"), this, [this] { find_tunnels(); });
  analysis->addAction(tr("&Simulate Excavation"), this, [this] { simulate_excavation(); });

  QMenu* view = menuBar()->addMenu(tr("&View"));
  view->setObjectName("viewMenu");
  QAction* reset = view->addAction(tr("&Reset Camera"), this, [this] { view_->reset_camera(); });
  reset->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_R));
  QAction* next = view->addAction(tr("&Next Scan"), this, [this] {
    time_bar_->slider()->setValue(time_bar_->slider()->value() + 1);
  });
  next->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_Right));
  QAction* previous = view->addAction(tr("&Previous Scan"), this, [this] {
    time_bar_->slider()->setValue(time_bar_->slider()->value() - 1);
  });
  previous->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_Left));
  view->addSeparator();
  QMenu* detail = view->addMenu(tr("Grain &Detail"));
  detail->setToolTipsVisible(true);
  auto* details = new QActionGroup(this);
  for (const int cells : {0, 2, 3, 4, 6}) {
    QAction* a = detail->addAction(cells == 0 ? tr("Automatic (by grain count)")
                                              : tr("%1 cells per grain radius").arg(cells));
    a->setCheckable(true);
    a->setChecked(cells == QSettings().value("meshDetail", 0).toInt());
    a->setToolTip(tr("Finer meshes look smoother and draw more slowly"));
    details->addAction(a);
    connect(a, &QAction::triggered, this, [this, cells] { set_mesh_detail(cells); });
  }
  view->addSeparator();
  QMenu* shots = view->addMenu(tr("Save &Screenshot"));
  const std::pair<const char*, const char*> views[] = {{"3D View…", "3d"},
                                                       {"Slices…", "slices"},
                                                       {"Cross Section…", "section"},
                                                       {"Plots…", "plots"},
                                                       {"Window…", "window"}};
  for (const auto& [label, name] : views) {
    const QString view_name = name;
    shots->addAction(tr(label), this, [this, view_name] {
      const QString path =
          QFileDialog::getSaveFileName(this, tr("Save screenshot"), {}, tr("PNG images (*.png)"));
      if (path.isEmpty()) {
        return;
      }
      QWidget* widget = show_view(view_name);
      QApplication::processEvents();
      const QImage image = widget->grab().toImage();
      QByteArray bytes;
      QBuffer buffer(&bytes);
      buffer.open(QIODevice::WriteOnly);
      try {
        if (!image.save(&buffer, "PNG")) {
          throw FileError("cannot encode the screenshot as PNG");
        }
        io::write_file_atomically(
            path.toStdString(),
            std::string(bytes.constData(), static_cast<std::size_t>(bytes.size())));
        status_text_->setText(tr("Saved %1").arg(path));
      } catch (const Error& e) {
        report_error(QString::fromStdString(e.what()));
      }
    });
  }
  view->addSeparator();
  for (QDockWidget* dock : findChildren<QDockWidget*>()) {
    view->addAction(dock->toggleViewAction());
  }

  QMenu* help = menuBar()->addMenu(tr("&Help"));
  QAction* keys = help->addAction(tr("&Mouse and Keys"), this, [this] {
    QMessageBox::information(
        this, tr("Mouse and keys"),
        tr("<h3>3D view</h3><p>Left-drag rotates, middle-drag pans, right-drag or wheel zooms; "
           "click a grain to see its properties.</p>"
           "<h3>Tunnel knots</h3><p>Choose a tunnel in the Tunnels panel: its knots become "
           "handles. Drag a knot to move it (the curve, angle and radius follow); Ctrl-click "
           "the curve to insert a knot; Shift-click a knot to delete it; type coordinates in "
           "the knot table. Lock a tunnel to protect it. Each edit is one undo step "
           "(Ctrl+Z / Ctrl+Shift+Z).</p>"
           "<h3>Time</h3><p>The time bar under the view steps through the scans "
           "(Ctrl+← / Ctrl+→, Space plays).</p>"
           "<h3>Slices</h3><p>Click to place the linked cursor; the wheel steps slices.</p>"));
  });
  keys->setShortcut(QKeySequence::HelpContents);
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
  connect(jobs_, &JobRunner::messaged, this,
          [this](const QString& name, const QString& message) { log_line(name + ": " + message); });
  connect(jobs_, &JobRunner::started, this, [this](const QString& name) {
    log_line(name + " started");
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
  if (scene_->live()) {
    scene_->set_live_frame(nullptr);  // back to the stored frames (or the new ones)
    view_->request_render();
  }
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
  log_line(status_text_->text());
}

void MainWindow::log_line(const QString& line) {
  if (log_ == nullptr)
    return;
  log_->appendPlainText(QTime::currentTime().toString("HH:mm:ss") + "  " + line);
}

void MainWindow::report_error(const QString& message) {
  std::fprintf(stderr, "burrow: error: %s\n", message.toLocal8Bit().constData());
  log_line("error: " + message);
  Q_EMIT error_reported(message);
  if (interactive_) {
    QMessageBox::critical(this, tr("Burrow"), message);
  }
}

void MainWindow::open_project(const QString& path) {
  // Unsaved edits from a session that ended without saving: offer them back.
  QString file_to_load = path;
  bool recovered = false;
  const QString autosave = path + ".autosave";
  // An autosave whose lock another window holds is that window's, not a crashed session's.
  if (interactive_ && QFileInfo::exists(autosave) &&
      QFileInfo(autosave).lastModified() > QFileInfo(path).lastModified() &&
      io::ProjectLock::try_acquire(autosave.toStdString(), "Burrow (checking the autosave)")) {
    const auto answer =
        QMessageBox::question(this, tr("Burrow"),
                              tr("%1 has unsaved edits from %2 (autosaved). Open them?")
                                  .arg(QFileInfo(path).fileName(),
                                       QFileInfo(autosave).lastModified().toString(Qt::TextDate)),
                              QMessageBox::Open | QMessageBox::Discard, QMessageBox::Open);
    if (answer == QMessageBox::Open) {
      file_to_load = autosave;
      recovered = true;
    } else {
      QFile::remove(autosave);
    }
  }
  auto loaded = std::make_shared<Project>();
  auto meshes = std::make_shared<std::shared_ptr<const scene::GrainMeshes>>();
  auto stamp = std::make_shared<io::FileStamp>();
  const std::string file = file_to_load.toStdString();
  jobs_->start(
      tr("Opening %1").arg(QFileInfo(path).fileName()),
      [loaded, meshes, stamp, file, project_file = path.toStdString(),
       detail = mesh_detail_](Progress progress) {
        *stamp = io::stamp_of(project_file);  // before reading: a write meanwhile shows later
        *loaded = io::load_project(file, progress.sub_range(0, 0.6));
        progress.begin_step("meshing the grains");
        *meshes = std::make_shared<const scene::GrainMeshes>(
            *loaded, mesh_detail_for(loaded->grains.size(), detail), progress.sub_range(0.6, 1.0));
      },
      [this, loaded, meshes, stamp, path, recovered] {
        path_ = path;
        disk_stamp_ = *stamp;
        claim_autosave();
        apply_project(std::make_shared<Project>(std::move(*loaded)), *meshes);
        undo_->clear();
        undo_->setClean();
        if (recovered) {
          // The recovered edits are not in the file yet: the project is modified.
          undo_->resetClean();
        }
        remember_recent(path);
        refresh_title();
      });
}

void MainWindow::segment_scan(const QString& scan_path, double voxel_size_mm,
                              bool detect_container) {
  auto result = std::make_shared<Project>();
  auto meshes = std::make_shared<std::shared_ptr<const scene::GrainMeshes>>();
  const std::string file = scan_path.toStdString();
  const Parameters parameters = project_->parameters;
  jobs_->start(
      tr("Segmenting %1").arg(QFileInfo(scan_path).fileName()),
      [result, meshes, file, voxel_size_mm, detect_container, parameters,
       detail = mesh_detail_](Progress progress) {
        io::ReadOptions read;
        if (voxel_size_mm > 0)
          read.voxel_size_mm = voxel_size_mm;
        const Volume scan = io::open_scan(file, read);  // streamed by the stage
        segment::GrainStageResult stage =
            segment::run_grain_stage(scan, parameters, {}, {.detect_container = detect_container},
                                     progress.sub_range(0.0, 1.0));
        const Container container = stage.container;
        *result =
            segment::make_segmented_project(std::move(stage), scan, file, parameters, container);
        *meshes = std::make_shared<const scene::GrainMeshes>(
            *result, mesh_detail_for(result->grains.size(), detail));
      },
      [this, result, meshes] {
        path_.clear();
        disk_stamp_.reset();
        apply_project(std::make_shared<Project>(std::move(*result)), *meshes);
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
  plots_->clear_live();
  // Snapshots travel worker → GUI through one slot: the latest wins, the view never queues
  // more than one redraw.
  const auto publish = [this](SimulationFrame&& snapshot) {
    bool post = false;
    {
      const std::lock_guard lock(live_mutex_);
      live_pending_ = std::make_shared<SimulationFrame>(std::move(snapshot));
      post = !live_posted_;
      live_posted_ = true;
    }
    if (post) {
      mailbox_->post([this] { show_live_frame(); });
    }
  };
  jobs_->start(
      tr("Simulating the excavation"),
      [before, after, publish](Progress progress) {
        // No checkpoint: the app's run is cancelled with the job and leaves the project as
        // it was; resumable runs are the command line's (burrow-cli simulate).
        dem::SimulateOptions options;
        options.on_snapshot = publish;
        dem::SimulateResult result =
            dem::run_simulate_stage(*before, before->parameters, options, progress);
        *after = *before;
        dem::apply_simulate_result(*after, std::move(result), before->parameters);
      },
      [this, before, after] {
        undo_->push(new ReplaceProjectCommand(this, tr("Simulate excavation"), before, after));
      });
}

void MainWindow::show_live_frame() {
  std::shared_ptr<SimulationFrame> frame;
  {
    const std::lock_guard lock(live_mutex_);
    frame = std::move(live_pending_);
    live_posted_ = false;
  }
  if (frame == nullptr || !jobs_->busy()) {
    return;  // the run ended before this snapshot was drawn
  }
  plots_->add_live_point(*frame);
  scene_->set_live_frame(std::move(frame));
  view_->request_render();
  Q_EMIT live_frame_shown();
}

void MainWindow::apply_project(std::shared_ptr<Project> project,
                               std::shared_ptr<const scene::GrainMeshes> meshes) {
  project_ = std::move(project);
  drag_.reset();
  if (meshes != nullptr) {
    meshes_ = std::move(meshes);
    meshes_grain_ids_ = project_->grains.id;
  } else if (meshes_ == nullptr || !same_grains(meshes_grain_ids_, *project_)) {
    meshes_ = project_->grains.size() == 0
                  ? nullptr
                  : std::make_shared<const scene::GrainMeshes>(
                        *project_, mesh_detail_for(project_->grains.size(), mesh_detail_));
    meshes_grain_ids_ = project_->grains.id;
  }
  const bool first = scene_->project() == nullptr;
  scene_->show(project_, meshes_, first || meshes != nullptr);
  QStringList labels;
  for (const int scan : scene::time_line(*project_)) {
    std::string label = scan == 0 ? "reference scan" : "scan " + std::to_string(scan);
    for (std::size_t k = 0; k < project_->excavation.frame_indices.size(); ++k) {
      if (project_->excavation.frame_indices[k] == scan) {
        label += " · " +
                 std::to_string(
                     static_cast<int>(std::lround(project_->excavation.frame_times_minutes[k]))) +
                 " min";
      }
    }
    labels << QString::fromStdString(label);
  }
  time_bar_->set_times(scene::time_line(*project_), labels);
  tunnels_->show_project(*project_);
  slices_->set_project(project_);  // keeps the loaded scan when this project has it too
  if (slices_->shown_scan() < 0 && slices_dock_->isVisible() && !project_->scans.empty()) {
    QTimer::singleShot(0, this, [this] {
      if (slices_->shown_scan() < 0 && !jobs_->busy()) {
        load_slices(slices_->chosen_scan());
      }
    });
  }
  refresh_scene();
  refresh_tunnel_views(true);
  refresh_views();
  refresh_title();
  Q_EMIT project_changed();
}

scene::ExplorerSettings MainWindow::current_settings() const {
  scene::ExplorerSettings s = display_->settings(time_bar_->scan());
  s.selected_tunnel = tunnels_->selected_id();
  return s;
}

void MainWindow::refresh_scene() {
  if (scene_->live() && !jobs_->busy()) {
    scene_->set_live_frame(nullptr);
  }
  scene_->update(current_settings());
  view_->request_render();
}

void MainWindow::refresh_tunnel_views(bool plots) {
  if (section_dock_->isVisible() || section_->panel() == nullptr) {
    section_->show_section(project_, meshes_, tunnels_->selected_id(), time_bar_->scan());
  }
  if (plots) {
    plots_->show_project(project_, tunnels_->selected_id());
  }
}

void MainWindow::export_project(ExportFormat format, const QString& path) {
  std::shared_ptr<const Project> snapshot = project_;
  const std::string target = path.toStdString();
  // An export never replaces the project or a scan it was made from (the file dialog's
  // "replace?" does not know which files those are).
  std::vector<std::string> inputs;
  if (!path_.isEmpty())
    inputs.push_back(path_.toStdString());
  for (const Scan& scan : snapshot->scans)
    if (!scan.volume.source_path.empty())
      inputs.push_back(scan.volume.source_path);
  for (const std::string& input : inputs)
    if (io::same_file(input, target)) {
      report_error(tr("Not exported: %1 is the project or one of its scans; choose another "
                      "file.")
                       .arg(path));
      return;
    }
  jobs_->start(
      tr("Exporting %1").arg(QFileInfo(path).fileName()),
      [snapshot, target, format](Progress progress) {
        const Project& p = *snapshot;
        const bool needs_avatars =
            format != ExportFormat::grains_csv && format != ExportFormat::contacts_csv &&
            format != ExportFormat::tunnels_csv && format != ExportFormat::knots_json;
        if (!needs_avatars && format != ExportFormat::grains_csv &&
            format != ExportFormat::contacts_csv && p.tunnels.empty())
          throw FileError("the project has no tunnels to export (Analysis ▸ Find Tunnels)");
        if (needs_avatars && p.avatars.size() == 0)
          throw FileError("the project has no avatars to export (segment a scan first)");
        switch (format) {
          case ExportFormat::grains_csv:
            io::write_file_atomically(target, io::grains_csv(p));
            break;
          case ExportFormat::contacts_csv:
            io::write_file_atomically(target, io::contacts_csv(p.contacts));
            break;
          case ExportFormat::tunnels_csv:
            io::write_tunnel_csvs(p.tunnels, target);
            break;
          case ExportFormat::knots_json:
            io::write_file_atomically(target, io::knots_json(p.tunnels));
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
      [] {}, false);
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
  const std::string file = target.toStdString();
  // A file that changed on disk since it was opened here (burrow-cli wrote it) is not
  // replaced without asking: the other writer's work would be lost.
  std::optional<io::FileStamp> expected;
  if (target == path_ && disk_stamp_)
    expected = *disk_stamp_;
  else if (target != path_)
    expected = io::stamp_of(file);  // Save As over a file: the one the dialog confirmed
  if (expected && io::stamp_of(file) != *expected) {
    const QString message = tr("%1 changed on disk since it was opened here (burrow-cli or "
                               "another program wrote it).")
                                .arg(QFileInfo(target).fileName());
    if (!interactive_) {
      report_error(message + tr(" Not saved: use Save As to keep both."));
      return;
    }
    const auto answer = QMessageBox::question(
        this, tr("Burrow"), message + tr(" Replace it with this project, losing those changes?"),
        QMessageBox::Save | QMessageBox::Cancel, QMessageBox::Cancel);
    if (answer != QMessageBox::Save) {
      return;
    }
    expected = io::stamp_of(file);  // the user chose to replace what is there now
  }
  // Edits are disabled while a job runs, so the worker may read the project in place.
  std::shared_ptr<const Project> snapshot = project_;
  auto saved = std::make_shared<io::FileStamp>();
  jobs_->start(
      tr("Saving %1").arg(QFileInfo(target).fileName()),
      [snapshot, file, expected, saved](Progress progress) {
        // The lock every Burrow writer holds (io::ProjectLock): a burrow-cli command that
        // is updating the file would otherwise lose its work, or this save its.
        const io::ProjectLock lock = io::ProjectLock::acquire(file, "Burrow (the desktop app)");
        if (expected && io::stamp_of(file) != *expected)
          throw FileError("'" + file +
                          "' changed on disk just now; not saved (your edits are kept): use "
                          "Save As to keep both");
        io::save_project(*snapshot, file, progress);
        *saved = io::stamp_of(file);
      },
      [this, target, saved] {
        if (autosave_lock_)
          QFile::remove(autosave_path());
        path_ = target;
        disk_stamp_ = *saved;
        claim_autosave();
        if (autosave_lock_)
          QFile::remove(autosave_path());
        undo_->setClean();
        remember_recent(target);
        refresh_title();
      });
}

void MainWindow::set_project(Project project, const QString& path) {
  path_ = path;
  disk_stamp_.reset();
  if (!path.isEmpty())
    disk_stamp_ = io::stamp_of(path.toStdString());
  claim_autosave();
  auto shown = std::make_shared<Project>(std::move(project));
  auto meshes = shown->grains.size() == 0
                    ? nullptr
                    : std::make_shared<const scene::GrainMeshes>(
                          *shown, mesh_detail_for(shown->grains.size(), mesh_detail_));
  apply_project(std::move(shown), std::move(meshes));
}

bool MainWindow::edit_tunnel(std::size_t index, const tunnel::KnotEdit& edit) {
  if (jobs_->reading_project()) {
    status_text_->setText(tr("Tunnels can be edited when the running job has finished"));
    return false;
  }
  if (index >= project_->tunnels.size()) {
    return false;
  }
  Tunnel after = project_->tunnels[index];
  try {
    tunnel::apply_knot_edit(after, edit, project_->grains, project_->excavation,
                            project_->parameters.tunnel);
  } catch (const Error& e) {
    report_error(QString::fromStdString(e.what()));
    tunnels_->refresh_tunnel(*project_);  // puts back a coordinate typed in error
    return false;
  }
  using Kind = tunnel::KnotEdit::Kind;
  const int id = after.id;
  const QString text =
      edit.kind == Kind::move     ? tr("Move knot %1 of tunnel %2").arg(edit.knot).arg(id)
      : edit.kind == Kind::insert ? tr("Insert knot %1 in tunnel %2").arg(edit.knot).arg(id)
      : edit.kind == Kind::remove ? tr("Delete knot %1 of tunnel %2").arg(edit.knot).arg(id)
      : edit.kind == Kind::lock   ? tr("Lock tunnel %1").arg(id)
                                  : tr("Unlock tunnel %1").arg(id);
  std::vector<Provenance> stages_after = project_->provenance;
  if (edit.kind != Kind::lock && edit.kind != Kind::unlock) {
    // The knots are the user's now: restamp the stage, so what depends on it shows stale.
    Project stamped;
    stamped.provenance = stages_after;
    stamped.parameters = project_->parameters;
    tunnel::record_hand_edit(stamped);
    stages_after = std::move(stamped.provenance);
  }
  undo_->push(new TunnelEditCommand(this, text, index, project_->tunnels[index], std::move(after),
                                    project_->provenance, std::move(stages_after)));
  return true;
}

bool MainWindow::begin_knot_drag(std::size_t tunnel, std::size_t knot) {
  if (tunnel >= project_->tunnels.size() || knot >= project_->tunnels[tunnel].knots.size()) {
    return false;
  }
  if (jobs_->reading_project()) {
    status_text_->setText(tr("Tunnels can be edited when the running job has finished"));
    return false;
  }
  if (project_->tunnels[tunnel].locked) {
    status_text_->setText(tr("Tunnel %1 is locked").arg(project_->tunnels[tunnel].id));
    return false;
  }
  drag_ = KnotDrag{tunnel, knot, project_->tunnels[tunnel], project_->provenance, false};
  return true;
}

void MainWindow::drag_knot_to(const Vec3& position) {
  if (!drag_ || jobs_->reading_project()) {
    return;  // a job (started by a shortcut mid-drag) reads the project: hold still
  }
  Tunnel moved = drag_->before;
  try {
    tunnel::apply_knot_edit(moved, {tunnel::KnotEdit::Kind::move, drag_->knot, position},
                            project_->grains, project_->excavation, project_->parameters.tunnel);
  } catch (const Error&) {
    return;  // a non-finite point under the cursor: keep the last good position
  }
  // Live, not yet an edit: the command is pushed once, when the drag ends.
  project_->tunnels[drag_->tunnel] = std::move(moved);
  drag_->moved = true;
  scene_->update_tunnels();
  tunnels_->refresh_tunnel(*project_);
  if (section_dock_->isVisible()) {
    section_->refresh();
  }
  view_->request_render();
}

void MainWindow::end_knot_drag() {
  if (!drag_) {
    return;
  }
  KnotDrag d = std::move(*drag_);
  drag_.reset();
  if (!d.moved) {
    return;
  }
  if (jobs_->reading_project()) {
    apply_tunnel(d.tunnel, d.before, d.stages_before);
    status_text_->setText(tr("The knot went back: a job started during the drag"));
    return;
  }
  const Tunnel after = project_->tunnels[d.tunnel];
  project_->tunnels[d.tunnel] = d.before;  // the command applies `after` as it is pushed
  tunnel::KnotEdit edit{tunnel::KnotEdit::Kind::move, d.knot, after.knots[d.knot]};
  edit_tunnel(d.tunnel, edit);
}

void MainWindow::apply_tunnel(std::size_t index, const Tunnel& tunnel,
                              const std::vector<Provenance>& stages) {
  if (index >= project_->tunnels.size()) {
    return;
  }
  project_->tunnels[index] = tunnel;
  project_->provenance = stages;
  scene_->update_tunnels();
  view_->request_render();
  tunnels_->refresh_tunnel(*project_);
  refresh_tunnel_views(true);
  refresh_views();
  Q_EMIT project_changed();
}

bool MainWindow::on_view_input(QInputEvent* event) {
  const auto type = event->type();
  if (type != QEvent::MouseButtonPress && type != QEvent::MouseMove &&
      type != QEvent::MouseButtonRelease) {
    return false;
  }
  auto* mouse = static_cast<QMouseEvent*>(event);
  const auto p = view_->display_point(mouse->position());
  if (type == QEvent::MouseButtonPress && mouse->button() == Qt::LeftButton) {
    const auto modifiers = mouse->modifiers();
    if (modifiers & Qt::ShiftModifier) {
      if (const auto knot = scene_->knot_at(p[0], p[1])) {
        edit_tunnel(knot->tunnel, {tunnel::KnotEdit::Kind::remove, knot->knot, {}});
        return true;
      }
    } else if (modifiers & Qt::ControlModifier) {
      if (const auto on_curve = scene_->tunnel_point_at(p[0], p[1])) {
        const Tunnel& t = project_->tunnels[on_curve->first];
        const double at = tunnel::nearest_parameter(t.knots, on_curve->second);
        const std::size_t k = tunnel::knot_insertion_index(t.knots.size(), at);
        edit_tunnel(on_curve->first, {tunnel::KnotEdit::Kind::insert, k, on_curve->second});
        return true;
      }
    } else if (const auto knot = scene_->knot_at(p[0], p[1])) {
      begin_knot_drag(knot->tunnel, knot->knot);
      return true;  // a press on a handle never rotates the camera
    }
    press_at_ = p;
  }
  if (type == QEvent::MouseButtonPress) {
    scene_->set_interacting(true);  // the camera may move: the coarse grains if many
    return false;
  }
  if (type == QEvent::MouseMove && drag_) {
    const Vec3& anchor = drag_->before.knots[drag_->knot];
    drag_knot_to(scene_->point_at_depth_of(anchor, p[0], p[1]));
    return true;
  }
  if (type == QEvent::MouseButtonRelease && drag_ && mouse->button() == Qt::LeftButton) {
    end_knot_drag();
    return true;
  }
  if (type == QEvent::MouseButtonRelease) {
    const bool coarse = scene_->showing_coarse();
    scene_->set_interacting(false);
    if (coarse) {
      view_->request_render();  // the full meshes again
    }
  }
  if (type == QEvent::MouseButtonRelease && mouse->button() == Qt::LeftButton) {
    if (press_at_ && std::abs((*press_at_)[0] - p[0]) + std::abs((*press_at_)[1] - p[1]) <= 3) {
      if (const auto row = scene_->grain_at(p[0], p[1])) {
        select_grain(*row);
      } else {
        scene_->set_picked(std::nullopt);  // a click on nothing clears the selection
        selection_->clear();
        view_->request_render();
      }
    }
    press_at_.reset();
  }
  return false;
}

bool MainWindow::set_parameters(const Parameters& parameters) {
  if (jobs_->reading_project()) {
    status_text_->setText(tr("Parameters can be changed when the running job has finished"));
    return false;
  }
  try {
    validate(parameters);
  } catch (const Error& e) {
    report_error(QString::fromStdString(e.what()));
    return false;
  }
  if (parameters == project_->parameters) {
    return true;
  }
  undo_->push(new ParametersCommand(this, project_->parameters, parameters));
  return true;
}

void MainWindow::apply_parameters(const Parameters& parameters) {
  project_->parameters = parameters;
  refresh_views();
  Q_EMIT project_changed();
}

void MainWindow::set_mesh_detail(int cells_per_radius, bool remember) {
  mesh_detail_ = (cells_per_radius >= 2 && cells_per_radius <= 8) ? cells_per_radius : 0;
  if (remember) {
    QSettings().setValue("meshDetail", mesh_detail_);
  }
  if (project_->grains.size() == 0) {
    return;
  }
  std::shared_ptr<const Project> shown = project_;
  auto meshes = std::make_shared<std::shared_ptr<const scene::GrainMeshes>>();
  const int detail = mesh_detail_for(shown->grains.size(), mesh_detail_);
  jobs_->start(
      tr("Meshing the grains"),
      [shown, meshes, detail](Progress progress) {
        *meshes = std::make_shared<const scene::GrainMeshes>(*shown, detail, progress);
      },
      [this, shown, meshes] {
        if (shown == project_) {
          meshes_ = *meshes;
          meshes_grain_ids_ = project_->grains.id;
          scene_->show(project_, meshes_, false);
          refresh_scene();
          refresh_tunnel_views(false);
        }
      });
}

void MainWindow::set_display(const scene::ExplorerSettings& settings) {
  display_->show_settings(settings);
  if (settings.selected_tunnel >= 0) {
    tunnels_->select(settings.selected_tunnel);
  }
  time_bar_->set_scan(settings.scan);
  refresh_scene();
  refresh_tunnel_views(false);
}

void MainWindow::select_grain(std::size_t row) {
  selection_->clear();
  const Project& p = *project_;
  if (row >= p.grains.size()) {
    return;
  }
  const GrainTable& g = p.grains;
  const auto add = [this](const QString& key, const QString& value) {
    new QTreeWidgetItem(selection_, {key, value});
  };
  const auto mm = [](const Vec3& x) {
    return QStringLiteral("%1, %2, %3")
        .arg(x[0] * 1e3, 0, 'f', 3)
        .arg(x[1] * 1e3, 0, 'f', 3)
        .arg(x[2] * 1e3, 0, 'f', 3);
  };
  scene_->set_picked(row);
  view_->request_render();
  add(tr("Row"), QString::number(row));
  add(tr("Label id"), QString::number(g.id[row]));
  add(tr("Volume"), tr("%1 mm³").arg(g.volume[row] * 1e9, 0, 'g', 4));
  add(tr("Equivalent radius"), tr("%1 mm").arg(g.equivalent_radius[row] * 1e3, 0, 'f', 3));
  add(tr("Radius (max)"), tr("%1 mm").arg(g.radius[row] * 1e3, 0, 'f', 3));
  add(tr("Sphericity"), QString::number(g.sphericity[row], 'f', 3));
  add(tr("Centroid"), tr("%1 mm").arg(mm(g.centroid[row])));
  add(tr("Coordination (scan)"), QString::number(g.coordination[row]));
  const double porosity = porosity_at(p.porosity, g.centroid[row]);
  add(tr("Local porosity"),
      std::isnan(porosity)
          ? tr("—")
          : tr("%1 (bulk %2)").arg(porosity, 0, 'f', 3).arg(p.porosity.bulk, 0, 'f', 3));
  const auto& removal = p.excavation.removal_frame;
  add(tr("Removed in scan"),
      row < removal.size() && removal[row] >= 0 ? QString::number(removal[row]) : tr("never"));
  const int scan = time_bar_->scan();
  const auto force = scene::grain_values(p, scene::GrainColouring::contact_force, scan)[row];
  const auto contacts = scene::grain_values(p, scene::GrainColouring::coordination, scan)[row];
  add(tr("Σ|F| at this scan"),
      std::isnan(force) ? tr("not simulated") : tr("%1 N").arg(force, 0, 'g', 4));
  add(tr("Contacts at this scan"), std::isnan(contacts) ? tr("—") : QString::number(contacts));
  status_text_->setText(tr("Grain %1 (row %2)").arg(g.id[row]).arg(row));
}

void MainWindow::load_slices(int scan) {
  if (scan < 0 || static_cast<std::size_t>(scan) >= project_->scans.size()) {
    return;
  }
  const Scan& s = project_->scans[static_cast<std::size_t>(scan)];
  if (s.volume.in_memory()) {
    // Aliasing: the volume lives as long as the project that holds it.
    slices_->show_volume(static_cast<std::size_t>(scan),
                         std::shared_ptr<const Volume>(project_, &s.volume));
    return;
  }
  auto volume = std::make_shared<Volume>();
  // A copy for the worker (the scan's voxels are not in it: they are what it loads).
  const Scan geometry = s;
  const std::string project_file = path_.toStdString();
  const bool started = jobs_->start(
      tr("Loading %1").arg(QString::fromStdString(s.name)),
      [volume, geometry, project_file](Progress progress) {
        *volume = io::load_scan_voxels(geometry, project_file, progress);
      },
      [this, volume, scan] { slices_->show_volume(static_cast<std::size_t>(scan), volume); },
      false);
  if (!started) {
    status_text_->setText(tr("The scan loads when the running job has finished"));
  }
}

QWidget* MainWindow::show_view(const QString& name) {
  if (name == "window") {
    return this;
  }
  if (name == "3d") {
    return centralWidget();
  }
  QDockWidget* dock = name == "slices"    ? slices_dock_
                      : name == "section" ? section_dock_
                      : name == "plots"   ? plots_dock_
                                          : nullptr;
  if (dock == nullptr) {
    return nullptr;
  }
  dock->show();
  dock->raise();
  return dock->widget();
}

QString MainWindow::autosave_path() const {
  if (!path_.isEmpty()) {
    return path_ + ".autosave";
  }
  const QString folder = QStandardPaths::writableLocation(QStandardPaths::AppDataLocation);
  QDir().mkpath(folder);
  return QDir(folder).filePath("untitled.burrow.autosave");
}

void MainWindow::claim_autosave() {
  autosave_lock_.reset();
  std::string held_by;
  autosave_lock_ =
      io::ProjectLock::try_acquire(autosave_path().toStdString(), "Burrow autosave", &held_by);
  if (!autosave_lock_)
    status_text_->setText(tr("Autosave is off in this window: %1 (save by hand)")
                              .arg(QString::fromStdString(held_by)));
}

void MainWindow::autosave() {
  if (!autosave_lock_ || undo_->isClean() || jobs_->busy() || drag_ ||
      project_->grains.size() == 0) {
    return;  // nothing to save, or not now (the next tick tries again)
  }
  std::shared_ptr<const Project> snapshot = project_;
  const std::string file = autosave_path().toStdString();
  jobs_->start(tr("Autosaving"), [snapshot, file](Progress progress) {
    io::save_project(*snapshot, file, progress);
  });
}

void MainWindow::rename_project(const QString& name) {
  if (jobs_->reading_project() || name == QString::fromStdString(project_->name)) {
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
  if (p.porosity.measured()) {
    auto* porosity = add(root, tr("Porosity"),
                         tr("bulk %1, %2 windows of %3 mm")
                             .arg(p.porosity.bulk, 0, 'f', 3)
                             .arg(p.porosity.porosity.size())
                             .arg(p.porosity.window * 1e3, 0, 'g', 3));
    porosity->setToolTip(1, tr("Grey-level porosity of the sand below %1 mm; by height in "
                               "Plots ▸ Porosity, per grain with Colour by ▸ Local porosity")
                                .arg(p.porosity.sand_top_z * 1e3, 0, 'f', 1));
  }
  const std::vector<std::string> stale = p.stale_stages();
  auto* stages =
      add(root, tr("Stages run"),
          stale.empty() ? QString::number(p.provenance.size())
                        : tr("%1, %2 out of date").arg(p.provenance.size()).arg(stale.size()));
  for (const Provenance& s : p.provenance) {
    const bool out_of_date = std::find(stale.begin(), stale.end(), s.stage) != stale.end();
    auto* item = add(stages, QString::fromStdString(s.stage),
                     (out_of_date ? tr("OUT OF DATE (an input changed after it) · ") : QString()) +
                         QStringLiteral("Burrow %1, %2")
                             .arg(QString::fromStdString(s.software_version),
                                  QString::fromStdString(s.created_utc)));
    if (out_of_date) {
      item->setForeground(1, QBrush(Qt::darkRed));
      item->setToolTip(1, tr("Run this stage again: a stage it depends on ran after it"));
    }
  }
  if (!stale.empty()) {
    tree_->expandItem(stages);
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
  if (!undo_->isClean()) {
    if (autosave_lock_)
      QFile::remove(autosave_path());  // discarded on purpose
  }
  if (interactive_) {
    QSettings settings;
    settings.setValue("windowGeometry", saveGeometry());
    settings.setValue("windowState", saveState());
  }
  event->accept();
}

}  // namespace burrow::ui
