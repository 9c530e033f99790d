#pragma once
// The desktop application's main window: the 3D view with its time bar, the panels around
// it (project, selection, display, tunnels, slices, cross section, plots), menus, the
// status bar with job progress, undo/redo, and the project's open/save/autosave life cycle.

#include <QMainWindow>
#include <QString>
#include <memory>
#include <mutex>
#include <optional>

#include "burrow/io/file_guard.h"
#include "burrow/model/project.h"
#include "burrow/tunnel/knot_edit.h"

class QAction;
class QDockWidget;
class QInputEvent;
class QLabel;
class QMenu;
class QPlainTextEdit;
class QProgressBar;
class QTimer;
class QToolButton;
class QTreeWidget;
class QUndoStack;

namespace burrow::scene {
class ExplorerScene;
class GrainMeshes;
struct ExplorerSettings;
}  // namespace burrow::scene

namespace burrow::ui {

class GuiMailbox;

struct MovieExportRequest;
class CrossSectionView;
class DisplayPanel;
class JobRunner;
class PlotsPanel;
class SliceViews;
class TimeBar;
class TunnelPanel;
class VtkView;

/// Surface-mesh detail (cells per grain radius) of the 3D view: `preferred` when it is
/// 2–8, else what keeps a project interactive on a software renderer — 3 up to 4,000
/// grains, 2 beyond (docs/performance.md, "The desktop app").
[[nodiscard]] int mesh_detail_for(std::size_t grains, int preferred = 0);

class MainWindow : public QMainWindow {
  Q_OBJECT

 public:
  explicit MainWindow(QWidget* parent = nullptr);
  ~MainWindow() override;

  /// Loads a project on the worker thread (and meshes its grains there); the window shows
  /// it when loading finished.
  void open_project(const QString& path);
  /// Saves on the worker thread (atomically); `path` empty means the current file.
  void save_project(const QString& path = {});
  /// Runs stage 1 (segment::run_grain_stage) on a scan on the worker thread and shows the
  /// result as a new, unsaved project. `voxel_size_mm` ≤ 0 takes the file's metadata.
  /// `detect_container`: find the container in the scan first (segment::detect_container)
  /// and mask it out; otherwise the whole volume counts as sand.
  void segment_scan(const QString& scan_path, double voxel_size_mm, bool detect_container = false);
  /// Runs stage 2 (track::run_track_stage) on the frames in a folder or matching a pattern
  /// on the worker thread; the result replaces the project's removals as one undoable
  /// edit. `voxel_size_mm` ≤ 0 takes the frames' metadata.
  void track_frames(const QString& frames, double voxel_size_mm);
  /// Runs stage 3 (tunnel::detect_tunnels) on the worker thread; one undoable edit.
  void find_tunnels();
  /// Runs stage 4 (dem::run_simulate_stage, the project's parameters) on the worker
  /// thread; its frames replace the project's as one undoable edit; cancel stops it. While
  /// it runs the 3D view and the Live plot draw its snapshots.
  void simulate_excavation();
  /// What File ▸ Export writes; runs on the worker thread.
  enum class ExportFormat {
    grains_csv,
    contacts_csv,
    tunnels_csv,
    knots_json,
    stl,
    vtp,
    vdb,
    lsdem
  };
  void export_project(ExportFormat format, const QString& path);
  /// Renders a movie of the current project (scene::render_movie, the code behind
  /// `burrow-cli render`) on the worker thread into request.path, atomically; cancel stops
  /// it and leaves nothing behind.
  void export_movie(const MovieExportRequest& request);
  /// Shows `project` as an unsaved project (used by tests and by stages run in the app).
  /// Meshes its grains on this thread: for small projects.
  void set_project(Project project, const QString& path);

  /// One hand edit of tunnel `tunnel` (index into Project::tunnels) as one undoable
  /// command; refused (with a message) while a job runs or when the edit is invalid.
  /// Returns whether it was applied.
  bool edit_tunnel(std::size_t tunnel, const tunnel::KnotEdit& edit);
  /// A knot drag as the mouse does it: begin at the knot, move (the curve, its metrics and
  /// the cross section follow live), end (one undoable command for the whole drag).
  bool begin_knot_drag(std::size_t tunnel, std::size_t knot);
  void drag_knot_to(const Vec3& position);
  void end_knot_drag();
  /// New parameters for the stages run next, validated, as one undoable edit (Analysis ▸
  /// Parameters…). Returns whether they were taken.
  bool set_parameters(const Parameters& parameters);
  /// Loads scan `scan` (index into Project::scans) for the slice views on the worker.
  void load_slices(int scan);

  /// When false, errors go to stderr and the `error_reported` signal only, not a dialog
  /// (for --screenshot and tests); autosave recovery is not offered.
  void set_interactive(bool interactive) { interactive_ = interactive; }

  /// The widget a `burrow --screenshot --view NAME` pictures: "window", "3d", "slices",
  /// "section", "plots"; raises its panel. Null for an unknown name.
  QWidget* show_view(const QString& name);

  [[nodiscard]] const Project* project() const { return project_.get(); }
  [[nodiscard]] const QString& project_path() const { return path_; }
  [[nodiscard]] VtkView* view() const { return view_; }
  [[nodiscard]] JobRunner* jobs() const { return jobs_; }
  [[nodiscard]] QUndoStack* undo_stack() const { return undo_; }
  [[nodiscard]] QTreeWidget* project_tree() const { return tree_; }
  [[nodiscard]] QTreeWidget* selection_tree() const { return selection_; }
  [[nodiscard]] scene::ExplorerScene* scene() const { return scene_.get(); }
  [[nodiscard]] TimeBar* time_bar() const { return time_bar_; }
  [[nodiscard]] DisplayPanel* display_panel() const { return display_; }
  [[nodiscard]] TunnelPanel* tunnel_panel() const { return tunnels_; }
  [[nodiscard]] SliceViews* slice_views() const { return slices_; }
  [[nodiscard]] CrossSectionView* cross_section() const { return section_; }
  [[nodiscard]] PlotsPanel* plots() const { return plots_; }
  /// The Log panel: every job's start and end, its warnings and figures
  /// (Progress::message), and errors, one line each.
  [[nodiscard]] QPlainTextEdit* log() const { return log_; }
  /// Where unsaved edits are autosaved (beside the project file, or in the app's data
  /// folder for an untitled project).
  [[nodiscard]] QString autosave_path() const;
  /// Writes the autosave now (on the worker; skipped when nothing is unsaved or a job runs,
  /// and in a window that does not hold the autosave's lock: see claim_autosave).
  void autosave();
  /// Whether this window autosaves: only one window may write a project's autosave, or a
  /// second would replace the first's unsaved edits (and a crash would lose them).
  [[nodiscard]] bool autosaves() const { return autosave_lock_.has_value(); }
  /// Shows `settings` in the 3D view and its panels (the time bar's scan, the Display
  /// panel's choices, the selected tunnel), as if chosen there.
  void set_display(const scene::ExplorerSettings& settings);
  /// The 3D view's grain mesh detail: 0 automatic (mesh_detail_for), else 2–8 cells per
  /// grain radius. Re-meshes the project shown on the worker. `remember`: keep it in the
  /// settings for the next session.
  void set_mesh_detail(int cells_per_radius, bool remember = true);
  [[nodiscard]] int mesh_detail() const { return mesh_detail_; }
  /// Shows the properties of grain `row` in the Selection panel.
  void select_grain(std::size_t row);

  /// Renames the project as one undoable edit.
  void rename_project(const QString& name);

 Q_SIGNALS:
  void project_changed();
  void error_reported(const QString& message);
  /// A running simulation published a snapshot (on the GUI thread).
  void live_frame_shown();

 protected:
  void dragEnterEvent(QDragEnterEvent* event) override;
  void dropEvent(QDropEvent* event) override;
  void closeEvent(QCloseEvent* event) override;

 private:
  friend class RenameProjectCommand;
  friend class ReplaceProjectCommand;
  friend class TunnelEditCommand;
  friend class ParametersCommand;
  void apply_parameters(const Parameters& parameters);
  void build_docks();
  void build_menus();
  void build_status_bar();
  void refresh_views();
  void refresh_title();
  void refresh_recent_menu();
  void refresh_scene();
  void refresh_tunnel_views(bool plots);
  void remember_recent(const QString& path);
  void report_error(const QString& message);
  void log_line(const QString& line);
  void on_job_finished(const QString& name, bool ok, bool cancelled, const QString& message);
  void apply_name(const QString& name);
  /// Shows `project` in place of the current one, keeping the file path; `meshes` made
  /// from it, or null to reuse the current ones when the grains are the same (else they
  /// are made here).
  void apply_project(std::shared_ptr<Project> project,
                     std::shared_ptr<const scene::GrainMeshes> meshes = nullptr);
  /// Sets tunnel `index` and the provenance (undo/redo of a tunnel edit).
  void apply_tunnel(std::size_t index, const Tunnel& tunnel, const std::vector<Provenance>& stages);
  bool on_view_input(QInputEvent* event);
  void show_live_frame();
  [[nodiscard]] scene::ExplorerSettings current_settings() const;

  // Edited in place only in its tunnels, provenance, parameters and name; every stage
  // replaces the whole project (an undoable ReplaceProjectCommand), so workers holding it
  // may read the rest (the Plots panel's does) while the user edits.
  std::shared_ptr<Project> project_;
  std::shared_ptr<const scene::GrainMeshes> meshes_;
  std::vector<std::uint32_t> meshes_grain_ids_;  ///< the grains meshes_ was made for
  QString path_;
  /// The project file as it was when opened or last saved here: a save over a file that
  /// changed since (burrow-cli wrote it) asks first, and never overwrites it silently.
  std::optional<io::FileStamp> disk_stamp_;
  /// The lock of autosave_path(), held while this window has the project open; empty when
  /// another window (or another Burrow) holds it: this one then does not autosave.
  std::optional<io::ProjectLock> autosave_lock_;
  bool interactive_{true};

  VtkView* view_{nullptr};
  std::unique_ptr<scene::ExplorerScene> scene_;
  TimeBar* time_bar_{nullptr};
  QTreeWidget* tree_{nullptr};
  QTreeWidget* selection_{nullptr};
  DisplayPanel* display_{nullptr};
  TunnelPanel* tunnels_{nullptr};
  SliceViews* slices_{nullptr};
  CrossSectionView* section_{nullptr};
  PlotsPanel* plots_{nullptr};
  QPlainTextEdit* log_{nullptr};
  QDockWidget* slices_dock_{nullptr};
  QDockWidget* section_dock_{nullptr};
  QDockWidget* plots_dock_{nullptr};
  QDockWidget* display_dock_{nullptr};
  QDockWidget* tunnels_dock_{nullptr};
  JobRunner* jobs_{nullptr};
  QUndoStack* undo_{nullptr};
  QLabel* status_text_{nullptr};
  QProgressBar* progress_bar_{nullptr};
  QToolButton* cancel_button_{nullptr};
  QMenu* recent_menu_{nullptr};
  QAction* save_action_{nullptr};
  QAction* save_as_action_{nullptr};
  QTimer* autosave_timer_{nullptr};
  /// Takes the lock of the current autosave_path() (after the path changed), or says in
  /// the status bar who holds it.
  void claim_autosave();
  int mesh_detail_{0};

  struct KnotDrag {
    std::size_t tunnel = 0, knot = 0;
    Tunnel before;
    std::vector<Provenance> stages_before;
    bool moved = false;
  };
  std::optional<KnotDrag> drag_;
  std::optional<std::array<int, 2>> press_at_;  ///< where a plain left press began (a click?)

  // Snapshots of a running simulation: written by the worker, read on the GUI thread.
  GuiMailbox* mailbox_;  ///< wakes the GUI thread for a new snapshot
  std::mutex live_mutex_;
  std::shared_ptr<SimulationFrame> live_pending_;
  bool live_posted_{false};
};

}  // namespace burrow::ui
