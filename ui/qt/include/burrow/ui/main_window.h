#pragma once
// The desktop application's main window: menus, the project tree, the 3D view, the status
// bar with job progress, and the project's open/save life cycle.

#include <QMainWindow>
#include <QString>
#include <memory>

#include "burrow/model/project.h"

class QAction;
class QLabel;
class QMenu;
class QProgressBar;
class QToolButton;
class QTreeWidget;
class QUndoStack;

namespace burrow::scene {
class ProjectScene;
}

namespace burrow::ui {

struct MovieExportRequest;
class JobRunner;
class VtkView;

class MainWindow : public QMainWindow {
  Q_OBJECT

 public:
  explicit MainWindow(QWidget* parent = nullptr);
  ~MainWindow() override;

  /// Loads a project on the worker thread; the window shows it when loading finished.
  void open_project(const QString& path);
  /// Saves on the worker thread (atomically); `path` empty means the current file.
  void save_project(const QString& path = {});
  /// Runs stage 1 (segment::run_grain_stage) on a scan on the worker thread and shows the
  /// result as a new, unsaved project. `voxel_size_mm` ≤ 0 takes the file's metadata.
  void segment_scan(const QString& scan_path, double voxel_size_mm);
  /// Runs stage 2 (track::run_track_stage) on the frames in a folder or matching a pattern
  /// on the worker thread; the result replaces the project's removals as one undoable
  /// edit. `voxel_size_mm` ≤ 0 takes the frames' metadata.
  void track_frames(const QString& frames, double voxel_size_mm);
  /// Runs stage 3 (tunnel::detect_tunnels) on the worker thread; one undoable edit.
  void find_tunnels();
  /// Runs stage 4 (dem::run_simulate_stage, the project's parameters) on the worker
  /// thread; its frames replace the project's as one undoable edit; cancel stops it.
  void simulate_excavation();
  /// What File ▸ Export writes; runs on the worker thread.
  enum class ExportFormat { grains_csv, contacts_csv, stl, vtp, vdb, lsdem };
  void export_project(ExportFormat format, const QString& path);
  /// Renders a movie of the current project (scene::render_movie, the code behind
  /// `burrow-cli render`) on the worker thread into request.path, atomically; cancel stops
  /// it and leaves nothing behind.
  void export_movie(const MovieExportRequest& request);
  /// Shows `project` as an unsaved project (used by tests and by stages run in the app).
  void set_project(Project project, const QString& path);

  /// When false, errors go to stderr and the `error_reported` signal only, not a dialog
  /// (for --screenshot and tests).
  void set_interactive(bool interactive) { interactive_ = interactive; }

  [[nodiscard]] const Project* project() const { return project_.get(); }
  [[nodiscard]] const QString& project_path() const { return path_; }
  [[nodiscard]] VtkView* view() const { return view_; }
  [[nodiscard]] JobRunner* jobs() const { return jobs_; }
  [[nodiscard]] QUndoStack* undo_stack() const { return undo_; }
  [[nodiscard]] QTreeWidget* project_tree() const { return tree_; }

  /// Renames the project as one undoable edit.
  void rename_project(const QString& name);

 Q_SIGNALS:
  void project_changed();
  void error_reported(const QString& message);

 protected:
  void dragEnterEvent(QDragEnterEvent* event) override;
  void dropEvent(QDropEvent* event) override;
  void closeEvent(QCloseEvent* event) override;

 private:
  friend class RenameProjectCommand;
  void build_menus();
  void build_status_bar();
  void refresh_views();
  void refresh_title();
  void refresh_recent_menu();
  void remember_recent(const QString& path);
  void report_error(const QString& message);
  void on_job_finished(const QString& name, bool ok, bool cancelled, const QString& message);
  void apply_name(const QString& name);
  friend class ReplaceProjectCommand;
  /// Shows `project` in place of the current one, keeping the file path.
  void apply_project(std::shared_ptr<Project> project);

  std::shared_ptr<Project> project_;
  QString path_;
  bool interactive_{true};

  VtkView* view_{nullptr};
  std::unique_ptr<scene::ProjectScene> scene_;
  QTreeWidget* tree_{nullptr};
  JobRunner* jobs_{nullptr};
  QUndoStack* undo_{nullptr};
  QLabel* status_text_{nullptr};
  QProgressBar* progress_bar_{nullptr};
  QToolButton* cancel_button_{nullptr};
  QMenu* recent_menu_{nullptr};
  QAction* save_action_{nullptr};
  QAction* save_as_action_{nullptr};
  QAction* container_action_{nullptr};
};

}  // namespace burrow::ui
