// Widget tests under Xvfb (xcb platform): the 3D view really draws, a drag moves the
// camera, and the main window runs jobs without blocking the GUI thread.

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkSphereSource.h>
#include <QApplication>
#include <QDir>
#include <QElapsedTimer>
#include <QFile>
#include <QFileInfo>
#include <QMouseEvent>
#include <QPlainTextEdit>
#include <QSignalSpy>
#include <QTemporaryDir>
#include <QTest>
#include <QTimer>
#include <QTreeWidget>
#include <QUndoStack>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <thread>

#include "burrow/dem/shapes.h"
#include "burrow/dem/simulate_stage.h"
#include "burrow/error.h"
#include "burrow/io/file_guard.h"
#include "burrow/io/project_file.h"
#include "burrow/io/volume_io.h"
#include "burrow/scene/virtual_display.h"
#include "burrow/synth/experiment.h"
#include "burrow/synth/starter_sample.h"
#include "burrow/tunnel/tunnels.h"
#include "burrow/ui/job_runner.h"
#include "burrow/ui/main_window.h"
#include "burrow/ui/movie_export_dialog.h"
#include "burrow/ui/vtk_view.h"
#include "ui_test_support.h"

using burrow::ui::MainWindow;
using burrow::ui::VtkView;

using burrow::ui::testing::differing_pixels;
using burrow::ui::testing::send_mouse;
using burrow::ui::testing::wait_for_render;

class UiTest : public QObject {
  Q_OBJECT

 private Q_SLOTS:
  void view_draws_an_object() {
    VtkView view;
    view.resize(320, 240);
    view.renderer()->GradientBackgroundOff();
    view.renderer()->SetBackground(0, 0, 0);
    vtkNew<vtkSphereSource> sphere;
    vtkNew<vtkPolyDataMapper> mapper;
    mapper->SetInputConnection(sphere->GetOutputPort());
    vtkNew<vtkActor> actor;
    actor->SetMapper(mapper);
    actor->GetProperty()->SetColor(1, 0, 0);
    view.renderer()->AddActor(actor);
    view.renderer()->ResetCamera();
    view.show();
    QVERIFY(QTest::qWaitForWindowExposed(&view));
    QVERIFY2(view.context_error().isEmpty(), qPrintable(view.context_error()));
    QVERIFY(wait_for_render(view, 0));
    const QImage frame = view.grabFramebuffer();
    QCOMPARE(frame.width(), qRound(320 * view.devicePixelRatioF()));
    const QRgb centre = frame.pixel(frame.width() / 2, frame.height() / 2);
    const QRgb corner = frame.pixel(2, 2);
    QVERIFY2(qRed(centre) > 100 && qGreen(centre) < 60 && qBlue(centre) < 60,
             qPrintable(QString("centre pixel %1").arg(centre, 8, 16)));
    QVERIFY2(qRed(corner) < 10 && qGreen(corner) < 10 && qBlue(corner) < 10,
             qPrintable(QString("corner pixel %1").arg(corner, 8, 16)));
    QCOMPARE(qAlpha(centre), 255);
  }

  void mouse_drag_rotates_the_camera() {
    VtkView view;
    view.resize(320, 240);
    vtkNew<vtkSphereSource> sphere;
    vtkNew<vtkPolyDataMapper> mapper;
    mapper->SetInputConnection(sphere->GetOutputPort());
    vtkNew<vtkActor> actor;
    actor->SetMapper(mapper);
    view.renderer()->AddActor(actor);
    view.renderer()->ResetCamera();
    view.show();
    QVERIFY(QTest::qWaitForWindowExposed(&view));
    QVERIFY(wait_for_render(view, 0));
    double before[3];
    view.renderer()->GetActiveCamera()->GetPosition(before);
    const QImage first = view.grabFramebuffer();

    const int renders = view.render_count();
    send_mouse(&view, QEvent::MouseButtonPress, {160, 120}, Qt::LeftButton, Qt::LeftButton);
    for (int x = 160; x <= 240; x += 10) {
      send_mouse(&view, QEvent::MouseMove, QPoint(x, 120), Qt::NoButton, Qt::LeftButton);
    }
    send_mouse(&view, QEvent::MouseButtonRelease, {240, 120}, Qt::LeftButton, Qt::NoButton);
    QVERIFY(wait_for_render(view, renders));
    double after[3];
    view.renderer()->GetActiveCamera()->GetPosition(after);
    const double moved =
        std::hypot(after[0] - before[0], after[1] - before[1], after[2] - before[2]);
    QVERIFY2(moved > 0.1, qPrintable(QString("camera moved by %1").arg(moved)));
    // A horizontal drag rotates about the view-up axis: the elevation is unchanged.
    QVERIFY(std::abs(after[1] - before[1]) < 1e-6);
    Q_UNUSED(first);
  }

  void main_window_shows_a_project_and_undoes_edits() {
    MainWindow window;
    window.set_interactive(false);
    window.resize(900, 600);
    window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&window));
    burrow::synth::StarterOptions options;
    options.grains = 30;
    window.set_project(burrow::synth::make_starter_project(options), {});
    QVERIFY(wait_for_render(*window.view(), window.view()->render_count()));
    const QImage frame = window.view()->grabFramebuffer();
    const QRgb corner = frame.pixel(1, 1);
    QVERIFY(differing_pixels(frame, corner) > 200);

    // The tree lists the grains.
    const auto items = window.project_tree()->findItems("Grains", Qt::MatchRecursive);
    QCOMPARE(items.size(), 1);
    QCOMPARE(items.front()->text(1).toULongLong(), window.project()->grains.size());

    const std::string original = window.project()->name;
    window.rename_project("renamed");
    QCOMPARE(window.project()->name, std::string("renamed"));
    QVERIFY(window.isWindowModified());
    window.undo_stack()->undo();
    QCOMPARE(window.project()->name, original);
    window.undo_stack()->redo();
    QCOMPARE(window.project()->name, std::string("renamed"));
  }

  void grains_without_avatars_are_drawn_as_spheres() {
    MainWindow window;
    window.set_interactive(false);
    window.resize(800, 600);
    window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&window));
    burrow::synth::StarterOptions options;
    options.grains = 20;
    burrow::Project project = burrow::synth::make_starter_project(options);
    project.avatars = {};  // as after segmentation, before avatars exist
    window.set_project(project, {});
    QVERIFY(wait_for_render(*window.view(), window.view()->render_count()));
    const QImage frame = window.view()->grabFramebuffer();
    int warm = 0;
    for (int y = 0; y < frame.height(); y += 2)
      for (int x = 0; x < frame.width(); x += 2) {
        const QRgb p = frame.pixel(x, y);
        warm += qRed(p) > qBlue(p) + 40 ? 1 : 0;  // sand-coloured, not the blue-grey background
      }
    QVERIFY2(warm > 200, qPrintable(QString("%1 sand-coloured pixels").arg(warm)));
  }

  void jobs_run_off_the_gui_thread_and_cancel_cleanly() {
    MainWindow window;
    window.set_interactive(false);
    const Qt::HANDLE gui_thread = QThread::currentThreadId();
    std::atomic<bool> ran_elsewhere{false};
    int ticks = 0;
    QTimer ticker;
    QObject::connect(&ticker, &QTimer::timeout, [&ticks] { ++ticks; });
    ticker.start(10);
    QSignalSpy finished(window.jobs(), &burrow::ui::JobRunner::finished);
    bool applied = false;
    QVERIFY(window.jobs()->start(
        "long job",
        [&ran_elsewhere, gui_thread](burrow::Progress progress) {
          ran_elsewhere = QThread::currentThreadId() != gui_thread;
          // Up to 60 s: long enough that it is still running however loaded the machine is
          // when the GUI has shown it is not blocked; the test cancels it long before.
          for (int i = 0; i < 12'000; ++i) {
            progress.check_cancelled();
            progress.update(i / 12'000.0);
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
          }
        },
        [&applied] { applied = true; }));
    QVERIFY(!window.jobs()->start("second", [](burrow::Progress) {}));  // one at a time
    // The GUI thread keeps processing timer events while the job runs. Waiting for a count
    // rather than a fixed time keeps this true on a loaded machine (it failed once when
    // heavy tests ran beside it and 300 ms gave fewer than ten 10 ms ticks).
    QTRY_VERIFY_WITH_TIMEOUT(ticks >= 10, 30000);
    QCOMPARE(finished.count(), 0);  // the ticks came while the job was still running
    window.jobs()->cancel();
    window.jobs()->wait_for_idle();
    QVERIFY(ran_elsewhere);
    QCOMPARE(finished.count(), 1);
    QCOMPARE(finished.front().at(2).toBool(), true);  // cancelled
    QVERIFY(!applied);
  }

  void opening_a_bad_file_reports_and_keeps_the_project() {
    QTemporaryDir dir;
    const QString good = dir.filePath("good.burrow");
    burrow::synth::StarterOptions options;
    options.grains = 10;
    burrow::io::save_project(burrow::synth::make_starter_project(options), good.toStdString());
    MainWindow window;
    window.set_interactive(false);
    window.open_project(good);
    window.jobs()->wait_for_idle();
    QCOMPARE(window.project_path(), good);
    const auto grains = window.project()->grains.size();
    QVERIFY(grains > 0);

    const QString cut = dir.filePath("cut.burrow");
    std::filesystem::copy_file(good.toStdString(), cut.toStdString());
    std::filesystem::resize_file(cut.toStdString(), 2000);
    QSignalSpy errors(&window, &MainWindow::error_reported);
    window.open_project(cut);
    window.jobs()->wait_for_idle();
    QCOMPARE(errors.count(), 1);
    QVERIFY(errors.front().at(0).toString().contains("cut.burrow"));
    QCOMPARE(window.project_path(), good);
    QCOMPARE(window.project()->grains.size(), grains);
  }

  void save_is_atomic_and_round_trips() {
    QTemporaryDir dir;
    MainWindow window;
    window.set_interactive(false);
    burrow::synth::StarterOptions options;
    options.grains = 12;
    window.set_project(burrow::synth::make_starter_project(options), {});
    const QString path = dir.filePath("saved.burrow");
    window.save_project(path);
    window.jobs()->wait_for_idle();
    QCOMPARE(window.project_path(), path);
    QVERIFY(!window.isWindowModified());
    // Level sets are stored to 1/1024 of a cell (docs/file-format.md); all else exactly.
    burrow::Project loaded = burrow::io::load_project(path.toStdString());
    const burrow::AvatarSet& shown = window.project()->avatars;
    QCOMPARE(loaded.avatars.phi.size(), shown.phi.size());
    for (std::size_t a = 0; a < shown.size(); ++a)
      for (auto i = shown.phi_offset[a]; i < shown.phi_offset[a + 1]; ++i)
        QVERIFY(std::abs(loaded.avatars.phi[i] - shown.phi[i]) <= shown.grid_spacing[a] / 1000);
    loaded.avatars.phi = shown.phi;
    QCOMPARE(loaded, *window.project());
    // The project, the lock every writer takes (io::ProjectLock) and the lock of the
    // autosave this window alone writes; no temporary.
    QCOMPARE(QDir(dir.path()).entryList(QDir::Files | QDir::Hidden),
             QStringList({".saved.burrow.autosave.lock", ".saved.burrow.lock", "saved.burrow"}));
  }

  // Another writer's work is never lost: a save while burrow-cli holds the project's lock
  // is refused naming it, and a project that changed on disk since it was opened is not
  // replaced without asking (here, without a display, not at all). The edits stay.
  void a_save_never_overwrites_another_writers_work() {
    QTemporaryDir dir;
    const std::string path = dir.filePath("p.burrow").toStdString();
    burrow::synth::StarterOptions options;
    options.grains = 10;
    burrow::io::save_project(burrow::synth::make_starter_project(options), path);
    MainWindow window;
    window.set_interactive(false);
    window.open_project(QString::fromStdString(path));
    window.jobs()->wait_for_idle();
    QSignalSpy errors(&window, &MainWindow::error_reported);
    {
      const auto cli = burrow::io::ProjectLock::acquire(path, "burrow-cli simulate");
      window.save_project();
      window.jobs()->wait_for_idle();
      QCOMPARE(errors.count(), 1);
      QVERIFY2(errors.back().at(0).toString().contains("is being written by burrow-cli simulate"),
               qPrintable(errors.back().at(0).toString()));
    }
    options.grains = 14;  // burrow-cli (or anything) replaces the file meanwhile
    const burrow::Project theirs = burrow::synth::make_starter_project(options);
    burrow::io::save_project(theirs, path);
    window.save_project();
    window.jobs()->wait_for_idle();
    QCOMPARE(errors.count(), 2);
    QVERIFY2(errors.back().at(0).toString().contains("changed on disk"),
             qPrintable(errors.back().at(0).toString()));
    QCOMPARE(burrow::io::load_project(path).grains.size(), theirs.grains.size());
    // Saved elsewhere, it goes; saved there again from then on, too.
    const QString other = dir.filePath("mine.burrow");
    window.save_project(other);
    window.jobs()->wait_for_idle();
    QCOMPARE(errors.count(), 2);
    QCOMPARE(window.project_path(), other);
    window.save_project();
    window.jobs()->wait_for_idle();
    QCOMPARE(errors.count(), 2);
  }

  void segmenting_a_scan_and_exporting_run_on_the_worker() {
    // A ball of radius 10 voxels (0.07 mm) in a noisy 40³ scan: one grain, one avatar.
    QTemporaryDir dir;
    burrow::Volume scan =
        burrow::Volume::allocate({40, 40, 40}, {7e-5, 7e-5, 7e-5}, burrow::VoxelType::uint8);
    auto voxels = scan.as<std::uint8_t>();
    std::size_t at = 0;
    for (int k = 0; k < 40; ++k)
      for (int j = 0; j < 40; ++j)
        for (int i = 0; i < 40; ++i, ++at) {
          const int d2 = (i - 20) * (i - 20) + (j - 20) * (j - 20) + (k - 20) * (k - 20);
          voxels[at] = static_cast<std::uint8_t>((d2 < 100 ? 200 : 40) + (at * 7919) % 11);
        }
    const QString path = dir.filePath("ball.tif");
    burrow::io::write_volume(scan, path.toStdString());
    MainWindow window;
    window.set_interactive(false);
    QSignalSpy errors(&window, &MainWindow::error_reported);
    window.segment_scan(path, 0);
    window.jobs()->wait_for_idle();
    QCOMPARE(errors.count(), 0);
    QCOMPARE(window.project()->grains.size(), std::size_t{1});
    QCOMPARE(window.project()->avatars.size(), std::size_t{1});
    QVERIFY(window.project()->provenance_of("segment") != nullptr);
    QVERIFY(window.project_path().isEmpty());  // new and unsaved
    window.export_project(MainWindow::ExportFormat::grains_csv, dir.filePath("g.csv"));
    window.jobs()->wait_for_idle();
    window.export_project(MainWindow::ExportFormat::stl, dir.filePath("a.stl"));
    window.jobs()->wait_for_idle();
    QCOMPARE(errors.count(), 0);
    QVERIFY(QFileInfo(dir.filePath("a.stl")).size() > 84);
    QFile csv(dir.filePath("g.csv"));
    QVERIFY(csv.open(QIODevice::ReadOnly));
    QCOMPARE(csv.readAll().count('\n'), 2);  // header and one grain
    // An export over the scan the project was made from is refused; the scan stays.
    const auto scan_bytes = QFileInfo(path).size();
    window.export_project(MainWindow::ExportFormat::grains_csv, path);
    window.jobs()->wait_for_idle();
    QCOMPARE(errors.count(), 1);
    QVERIFY(errors.back().at(0).toString().contains("is the project or one of its scans"));
    QCOMPARE(QFileInfo(path).size(), scan_bytes);
    errors.clear();
    // A scan with nothing in it: an error naming the file, the project unchanged.
    burrow::Volume empty =
        burrow::Volume::allocate({20, 20, 20}, {7e-5, 7e-5, 7e-5}, burrow::VoxelType::uint8);
    const QString empty_path = dir.filePath("empty.tif");
    burrow::io::write_volume(empty, empty_path.toStdString());
    window.segment_scan(empty_path, 0);
    window.jobs()->wait_for_idle();
    QCOMPARE(errors.count(), 1);
    QVERIFY(errors.front().at(0).toString().contains("empty.tif"));
    QCOMPARE(window.project()->grains.size(), std::size_t{1});
    // Asked to find a container in a scan with nothing in it: an error naming the file and
    // the container, the project unchanged.
    window.segment_scan(empty_path, 0, true);
    window.jobs()->wait_for_idle();
    QCOMPARE(errors.count(), 2);
    QVERIFY(errors.back().at(0).toString().contains("empty.tif"));
    QVERIFY(errors.back().at(0).toString().contains("container"));
    QCOMPARE(window.project()->grains.size(), std::size_t{1});
  }

  void tracking_and_tunnels_are_undoable_worker_jobs() {
    // A 60-grain synthetic experiment; the project holds the truth's grains (as spheres).
    QTemporaryDir dir;
    burrow::synth::ExperimentOptions options = burrow::synth::experiment_preset("tiny");
    options.grains = 60;
    const std::filesystem::path exp = dir.filePath("exp").toStdString();
    burrow::synth::write_experiment(options, exp);
    const burrow::synth::ExperimentTruth truth = burrow::synth::read_truth(exp / "truth.h5");
    burrow::Project project;
    project.name = "tracked";
    project.grains = truth.grains;
    // Few grains: let the removals near the surface and small groups make tunnels too.
    project.parameters.tunnel.surface_layer_mm = 0;
    project.parameters.tunnel.min_grains = 4;
    MainWindow window;
    window.set_interactive(false);
    QSignalSpy errors(&window, &MainWindow::error_reported);
    window.set_project(project, {});
    window.track_frames(QString::fromStdString((exp / "frames").string()), 0);
    window.jobs()->wait_for_idle();
    QCOMPARE(errors.count(), 0);
    QVERIFY(window.project()->provenance_of("track") != nullptr);
    QCOMPARE(window.project()->excavation.removal_frame, truth.removal_frame);
    QCOMPARE(window.project()->scans.size(), std::size_t{4});  // the four frames
    window.find_tunnels();
    window.jobs()->wait_for_idle();
    QCOMPARE(errors.count(), 0);
    // The app's tunnels are the core's for the same removals and parameters.
    QVERIFY(window.project()->provenance_of("tunnels") != nullptr);
    QVERIFY(!window.project()->tunnels.empty());
    QVERIFY(window.project()->tunnels ==
            burrow::tunnel::detect_tunnels(window.project()->grains, window.project()->excavation,
                                           window.project()->parameters.tunnel));
    QCOMPARE(window.undo_stack()->count(), 2);
    window.undo_stack()->undo();
    QVERIFY(window.project()->provenance_of("tunnels") == nullptr);
    window.undo_stack()->undo();
    QVERIFY(window.project()->provenance_of("track") == nullptr);
    QVERIFY(window.project()->scans.empty());
    window.undo_stack()->redo();
    QCOMPARE(window.project()->excavation.removal_frame, truth.removal_frame);
    // Frames that are not there: an error naming the folder, the project unchanged.
    window.track_frames(dir.filePath("nothing"), 0);
    window.jobs()->wait_for_idle();
    QCOMPARE(errors.count(), 1);
    QVERIFY(errors.front().at(0).toString().contains("nothing"));
    QCOMPARE(window.project()->excavation.removal_frame, truth.removal_frame);
  }

  void simulation_is_an_undoable_cancellable_worker_job() {
    // Twenty ellipsoids in a frustum, one removed at frame 1; a few hundred steps a frame.
    auto shapes = std::make_shared<burrow::AvatarSet>();
    burrow::dem::append_ellipsoid(*shapes, {1e-3, 0.9e-3, 0.8e-3}, 2650, 150);
    const burrow::AvatarView v = shapes->view(0);
    burrow::Project project;
    project.name = "dem";
    project.container = {{0, 0, 0}, 6.5e-3, 7.5e-3, 20e-3};
    burrow::Scan reference;
    reference.role = burrow::ScanRole::reference;
    reference.volume.spacing = {70e-6, 70e-6, 70e-6};
    project.scans.push_back(reference);
    project.grains.resize(20);
    for (std::uint32_t i = 0; i < 20; ++i) {
      const burrow::Vec3 x{((i % 4) - 1.5) * 2.3e-3, (((i / 4) % 4) - 1.5) * 2.3e-3,
                           1.2e-3 + (i / 16) * 2.3e-3};
      project.grains.id[i] = i + 1;
      project.grains.centroid[i] = x;
      project.avatars.append(i + 1, v.grid_dims, v.grid_spacing, v.grid_origin, v.phi, v.nodes,
                             v.mass, x, v.principal_inertia, {1, 0, 0, 0});
    }
    project.excavation.frame_indices = {1};
    project.excavation.frame_times_minutes = {10};
    project.excavation.removal_frame.assign(20, burrow::Excavation::never_removed);
    project.excavation.moved.assign(20, 0);
    project.excavation.removal_frame[19] = 1;
    project.parameters.dem.max_steps_per_frame = 300;
    MainWindow window;
    window.set_interactive(false);
    QSignalSpy errors(&window, &MainWindow::error_reported);
    window.set_project(project, {});
    window.simulate_excavation();
    window.jobs()->wait_for_idle();
    QCOMPARE(errors.count(), 0);
    QCOMPARE(window.project()->simulation_frames.size(), std::size_t{2});
    QCOMPARE(window.project()->simulation_frames[1].grain_rows.size(), std::size_t{19});
    // The app's frames are the core's for the same project and parameters.
    const burrow::dem::SimulateResult core =
        burrow::dem::run_simulate_stage(project, project.parameters, {});
    QVERIFY(window.project()->simulation_frames == core.frames);
    window.undo_stack()->undo();
    QVERIFY(window.project()->simulation_frames.empty());
    // Cancelled at once: nothing changes, no error dialog.
    burrow::Project slow = project;
    slow.parameters.dem.max_steps_per_frame = 2'000'000;
    slow.parameters.dem.unbalanced_force_tolerance = 0;
    slow.parameters.dem.force_balance_criterion = true;
    window.set_project(slow, {});
    QSignalSpy finished(window.jobs(), &burrow::ui::JobRunner::finished);
    window.simulate_excavation();
    window.jobs()->cancel();
    window.jobs()->wait_for_idle();
    QCOMPARE(errors.count(), 0);
    QVERIFY(window.project()->simulation_frames.empty());
    QCOMPARE(finished.count(), 1);
    QVERIFY(finished.front().at(2).toBool());  // cancelled
    // Two grains nearly at one place (half a millimetre apart; exactly at one place every
    // node would lie on the other's surface): the run stops, names them, and the Log
    // panel keeps it.
    burrow::Project stacked = project;
    burrow::AvatarSet avatars;
    for (std::size_t a = 0; a < stacked.avatars.size(); ++a) {
      const burrow::AvatarView a_view = stacked.avatars.view(a);
      burrow::Vec3 x = stacked.avatars.center_of_mass[a == 19 ? 18 : a];
      if (a == 19)
        x[0] += 0.5e-3;
      avatars.append(stacked.avatars.grain_id[a], a_view.grid_dims, a_view.grid_spacing,
                     a_view.grid_origin, a_view.phi, a_view.nodes, stacked.avatars.mass[a], x,
                     stacked.avatars.principal_inertia[a], {1, 0, 0, 0});
    }
    stacked.avatars = std::move(avatars);
    window.set_project(stacked, {});
    window.simulate_excavation();
    window.jobs()->wait_for_idle();
    QVERIFY2(errors.count() == 1, qPrintable(window.log()->toPlainText()));
    const QString error = errors.front().at(0).toString();
    QVERIFY2(error.contains("grain 19") && error.contains("grain 20") &&
                 error.contains("overlap") && error.contains("frame 0"),
             qPrintable(error));
    QVERIFY(window.project()->simulation_frames.empty());
    const QString log = window.log()->toPlainText();
    QVERIFY2(log.contains("error: " + error), qPrintable(log));
    QVERIFY2(log.contains("relaxed") || log.contains("started"), qPrintable(log));
  }

  void movie_export_renders_off_screen_on_the_worker_while_the_view_draws() {
    MainWindow window;
    window.set_interactive(false);
    window.resize(640, 400);
    window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&window));
    QSignalSpy errors(&window, &MainWindow::error_reported);
    burrow::synth::StarterOptions options;
    options.grains = 30;
    window.set_project(burrow::synth::make_starter_project(options), {});
    QTemporaryDir dir;
    // The dialog's defaults: a file beside the project named after the kind.
    burrow::ui::MovieExportDialog dialog(*window.project(), dir.filePath("p.burrow"));
    burrow::ui::MovieExportRequest request = dialog.request();
    QCOMPARE(request.kind, burrow::scene::MovieKind::orbit);  // no tunnels: the turntable
    QCOMPARE(request.path, dir.filePath("p-orbit.mp4"));
    request.options.width = 160;
    request.options.height = 96;
    request.options.fps = 6;
    request.options.duration_s = 1;
    request.format = burrow::scene::MovieFormat::png;
    request.path = dir.filePath("frames");
    const int renders = window.view()->render_count();
    window.export_movie(request);
    // The GUI thread stays free: the view can draw while the job runs.
    window.view()->request_render();
    QVERIFY(wait_for_render(*window.view(), renders));
    window.jobs()->wait_for_idle();
    QCOMPARE(errors.count(), 0);
    QDir frames(dir.filePath("frames"));
    QCOMPARE(frames.entryList({"frame_*.png"}, QDir::Files).size(), 6);
    const QImage first(frames.filePath("frame_00000.png"));
    QCOMPARE(first.size(), QSize(160, 96));
    QVERIFY(differing_pixels(first, first.pixel(1, 1)) > 100);
    // A kind the project cannot show is an error, and leaves nothing.
    request.kind = burrow::scene::MovieKind::flythrough;
    request.path = dir.filePath("fly");
    window.export_movie(request);
    window.jobs()->wait_for_idle();
    QCOMPARE(errors.count(), 1);
    QVERIFY(errors.front().at(0).toString().contains("needs tunnels"));
    QVERIFY(!QFileInfo::exists(dir.filePath("fly")));
  }
};

int main(int argc, char** argv) {
  burrow::scene::enable_threaded_x11();
  VtkView::set_default_surface_format();
  QApplication app(argc, argv);
  QApplication::setOrganizationName("BurrowTests");
  UiTest test;
  return QTest::qExec(&test, argc, argv);
}

#include "test_ui.moc"
