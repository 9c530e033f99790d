// The app's views on a demo project (`burrow-cli demo --preset tiny` with 150 grains:
// synthesised, segmented, tracked, tunnels, simulated) under Xvfb: each view draws, the time bar
// and the display settings change what is drawn as they should, a knot drag changes the tunnel's
// metrics and undo restores them exactly, a simulation publishes live snapshots while the
// GUI keeps processing events, and autosave writes the unsaved edits.

#include <vtkCamera.h>
#include <vtkGenericRenderWindowInteractor.h>
#include <vtkRenderer.h>
#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QElapsedTimer>
#include <QFile>
#include <QFileInfo>
#include <QLabel>
#include <QMouseEvent>
#include <QProcess>
#include <QSignalSpy>
#include <QSlider>
#include <QTableWidget>
#include <QTemporaryDir>
#include <QTest>
#include <QTimer>
#include <QTreeWidget>
#include <QUndoStack>
#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>

#include "burrow/io/project_file.h"
#include "burrow/model/porosity_queries.h"
#include "burrow/params/parameters.h"
#include "burrow/scene/cross_section_panel.h"
#include "burrow/scene/explorer_scene.h"
#include "burrow/scene/virtual_display.h"
#include "burrow/tunnel/tunnels.h"
#include "burrow/ui/cross_section_view.h"
#include "burrow/ui/explorer_controls.h"
#include "burrow/ui/job_runner.h"
#include "burrow/ui/main_window.h"
#include "burrow/ui/parameters_dialog.h"
#include "burrow/ui/plots_panel.h"
#include "burrow/ui/slice_views.h"
#include "burrow/ui/tunnel_panel.h"
#include "burrow/ui/vtk_view.h"
#include "ui_test_support.h"

using burrow::ui::MainWindow;
using burrow::ui::VtkView;

namespace {

using burrow::ui::testing::send_mouse;

bool wait_for_render(VtkView& view) {
  return burrow::ui::testing::wait_for_render(view, view.render_count());
}

// Pixels (every other one) that differ from the view's corner, its background.
int drawn_pixels(VtkView& view) {
  if (!wait_for_render(view)) {
    return -1;
  }
  const QImage image = view.grabFramebuffer();
  return burrow::ui::testing::differing_pixels(image, image.pixel(1, 1));
}

}  // namespace

class ViewsTest : public QObject {
  Q_OBJECT

 private Q_SLOTS:
  void initTestCase() {
    QVERIFY(dir_.isValid());
    QProcess cli;
    // The tiny demo, smaller: 150 grains through every stage in about half a minute.
    cli.start(BURROW_CLI,
              {"demo", "--preset", "tiny", "--grains", "150", "--max-steps", "300", "--out",
               dir_.filePath("demo"), "--no-gui", "--no-movies", "--no-repose", "--quiet"});
    QVERIFY(cli.waitForFinished(600000));
    QVERIFY2(cli.exitCode() == 0, cli.readAllStandardError().constData());
    project_path_ = dir_.filePath("demo/demo.burrow");
    QVERIFY(QFileInfo::exists(project_path_));
  }

  void every_view_draws_the_demo_project() {
    MainWindow window;
    window.set_interactive(false);
    window.resize(1280, 860);
    window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&window));
    QSignalSpy errors(&window, &MainWindow::error_reported);
    window.open_project(project_path_);
    window.jobs()->wait_for_idle();
    QCOMPARE(errors.count(), 0);
    const burrow::Project& p = *window.project();
    QVERIFY(!p.tunnels.empty());
    QVERIFY(!p.simulation_frames.empty());
    auto* scene = window.scene();

    // 3D: the reference scan shows every grain.
    QVERIFY(drawn_pixels(*window.view()) > 2000);
    QCOMPARE(scene->drawn_grains() + scene->culled_grains(), p.grains.size());
    QCOMPARE(scene->ghosted_grains(), std::size_t{0});
    // The last scan: the grains removed by then are ghosted, not drawn.
    auto* slider = window.time_bar()->slider();
    slider->setValue(slider->maximum());
    const int last = window.time_bar()->scan();
    std::size_t removed = 0;
    for (const auto r : p.excavation.removal_frame) {
      removed += (r >= 0 && r <= last) ? 1 : 0;
    }
    QVERIFY(removed > 0);
    QCOMPARE(scene->ghosted_grains(), removed);
    QCOMPARE(scene->drawn_grains() + scene->culled_grains(), p.grains.size() - removed);
    // Highlighted: drawn again, all of them.
    auto* removed_mode = window.display_panel()->findChild<QComboBox*>("removedGrains");
    removed_mode->setCurrentIndex(
        removed_mode->findData(static_cast<int>(burrow::scene::RemovedGrains::highlight)));
    QCOMPARE(scene->drawn_grains() + scene->culled_grains(), p.grains.size());
    QCOMPARE(scene->ghosted_grains(), std::size_t{0});
    // Translucent grains: none is skipped as buried.
    window.display_panel()->findChild<QSlider*>("grainOpacity")->setValue(50);
    QCOMPARE(scene->drawn_grains(), p.grains.size());
    QCOMPARE(scene->culled_grains(), std::size_t{0});
    window.display_panel()->findChild<QSlider*>("grainOpacity")->setValue(100);
    // Coloured by contact force at a simulated scan: a range of real forces.
    auto* colouring = window.display_panel()->findChild<QComboBox*>("colouring");
    colouring->setCurrentIndex(
        colouring->findData(static_cast<int>(burrow::scene::GrainColouring::contact_force)));
    QVERIFY(scene->value_range().second > 0);
    // Coloured by local porosity: the segmented demo has a porosity field, and its windows'
    // values are porosities, strictly between 0 and 1, and not all the same.
    QVERIFY(p.porosity.measured());
    colouring->setCurrentIndex(
        colouring->findData(static_cast<int>(burrow::scene::GrainColouring::porosity)));
    QVERIFY(scene->value_range().first > 0);
    QVERIFY(scene->value_range().second < 1);
    QVERIFY(scene->value_range().first < scene->value_range().second);
    colouring->setCurrentIndex(
        colouring->findData(static_cast<int>(burrow::scene::GrainColouring::contact_force)));
    // Force chains: drawn at a simulated scan, fewer with a higher threshold, none at 100%.
    window.display_panel()->findChild<QCheckBox*>("forceChains")->setChecked(true);
    auto* threshold = window.display_panel()->findChild<QSlider*>("forceThreshold");
    threshold->setValue(0);
    const std::size_t all_chains = scene->drawn_force_chains();
    // At most one chain per grain–grain contact of the scan shown, and some (the short
    // simulation of this small demo leaves a few tens of contacts, not all between grains).
    std::size_t grain_contacts = 0;
    for (const auto& f : p.simulation_frames)
      if (f.frame_index == last)
        for (const auto& c : f.contacts)
          grain_contacts += c.second != burrow::ContactRecord::wall_contact ? 1 : 0;
    QVERIFY(grain_contacts > 2);
    QVERIFY(all_chains > 2);
    QVERIFY(all_chains <= grain_contacts);
    threshold->setValue(50);
    QVERIFY(scene->drawn_force_chains() < all_chains);
    QVERIFY(drawn_pixels(*window.view()) > 2000);
    threshold->setValue(0);
    window.display_panel()->findChild<QDoubleSpinBox*>("forceRegion")->setValue(2.0);
    const std::size_t near_tunnels = scene->drawn_force_chains();
    QVERIFY(near_tunnels < all_chains);
    window.display_panel()->findChild<QDoubleSpinBox*>("forceRegion")->setValue(0);
    // A horizontal slab: the chains whose contact point lies below a height between those of
    // the grain contacts at this scan (not half the packing's height: after the demo's 300
    // steps its few contacts may all lie below that).
    std::vector<double> heights_mm;
    for (const auto& f : p.simulation_frames)
      if (f.frame_index == last)
        for (const auto& c : f.contacts)
          if (c.second != burrow::ContactRecord::wall_contact)
            heights_mm.push_back(c.point[2] * 1e3);
    std::sort(heights_mm.begin(), heights_mm.end());
    // The widest gap between two heights, so that the spin box's 0.1 mm steps cannot move a
    // contact across the boundary.
    std::size_t split = 1;
    for (std::size_t k = 1; k < heights_mm.size(); ++k)
      if (heights_mm[k] - heights_mm[k - 1] > heights_mm[split] - heights_mm[split - 1])
        split = k;
    QVERIFY(heights_mm.size() >= 2 && heights_mm[split] - heights_mm[split - 1] > 0.2);
    window.display_panel()
        ->findChild<QDoubleSpinBox*>("forceSlabMax")
        ->setValue(0.5 * (heights_mm[split - 1] + heights_mm[split]));
    const std::size_t bottom_half = scene->drawn_force_chains();
    QVERIFY(bottom_half > 0 && bottom_half < all_chains);
    if (all_chains == heights_mm.size())  // every grain contact drawn: exactly those below
      QCOMPARE(bottom_half, split);
    window.display_panel()->findChild<QDoubleSpinBox*>("forceSlabMax")->setValue(0);
    QCOMPARE(scene->drawn_force_chains(), all_chains);

    // Picking: a click at the centre of the view selects a grain.
    slider->setValue(0);
    const QPoint centre(window.view()->width() / 2, window.view()->height() / 2);
    send_mouse(window.view(), QEvent::MouseButtonPress, centre, Qt::LeftButton, Qt::LeftButton);
    send_mouse(window.view(), QEvent::MouseButtonRelease, centre, Qt::LeftButton, Qt::NoButton);
    QVERIFY(window.selection_tree()->topLevelItemCount() > 5);
    QCOMPARE(window.selection_tree()->topLevelItem(0)->text(0), QString("Row"));
    QVERIFY(scene->picked().has_value());
    QCOMPARE(window.selection_tree()->topLevelItem(0)->text(1), QString::number(*scene->picked()));

    // Slices: the reference scan loads on the worker and all three views draw it.
    window.show_view("slices");
    window.load_slices(0);
    window.jobs()->wait_for_idle();
    QCOMPARE(errors.count(), 0);
    auto* slices = window.slice_views();
    QCOMPARE(slices->shown_scan(), 0);
    for (const auto axis : {burrow::scene::SliceAxis::axial, burrow::scene::SliceAxis::coronal,
                            burrow::scene::SliceAxis::sagittal}) {
      QVERIFY2(drawn_pixels(*slices->view(axis)) > 500,
               qPrintable(QString("slice view %1").arg(static_cast<int>(axis))));
    }
    // The linked cursor puts every view on the slice through the point.
    const burrow::Vec3 point = p.grains.centroid[p.grains.size() / 2];
    slices->set_cursor(point);
    for (const auto axis : {burrow::scene::SliceAxis::axial, burrow::scene::SliceAxis::coronal,
                            burrow::scene::SliceAxis::sagittal}) {
      QCOMPARE(slices->slider(axis)->value(),
               static_cast<int>(slices->scene(axis).slice_of(point)));
    }

    // Cross section: the selected tunnel's section at the last scan, with the removed
    // centroids, their hull and radius.
    slider->setValue(slider->maximum());
    window.show_view("section");
    window.tunnel_panel()->select(p.tunnels.front().id);
    auto* section = window.cross_section();
    QVERIFY(section->panel() != nullptr);
    section->slider()->setValue(section->slider()->maximum() / 2);
    QVERIFY(drawn_pixels(*section->view()) > 300);
    QVERIFY(section->info()->text().contains("removed centroids"));
    // At the last scan the panel's wall is the analysis's: the same grains, the same rule.
    // (The view shows the path from the end nearest the top: the tunnel's samples, perhaps
    // reversed.)
    const auto path = burrow::scene::section_path(p.tunnels.front());
    const auto& middle = path.samples[static_cast<std::size_t>(section->slider()->value())];
    QVERIFY(section->info()->text().contains("wall radius"));
    QVERIFY(middle.wall_radius > 0);
    QVERIFY(std::abs(section->panel()->wall_radius() - middle.wall_radius) < 1e-9);
    QVERIFY(section->panel()->centroid_count() > 0);

    // Plots: the selected tunnel's samples, removed and kept volumes, one point per
    // simulated scan.
    window.show_view("plots");
    window.plots()->wait_for_idle();
    const auto& along = window.plots()->data(burrow::ui::PlotsPanel::along_tunnel);
    QCOMPARE(along.series.size(), std::size_t{4});  // angle, hull, wall and tube radius
    QCOMPARE(along.series[0].points.size(), p.tunnels.front().samples.size());
    QCOMPARE(along.series[2].points.size(), p.tunnels.front().samples.size());
    QVERIFY(std::any_of(along.series[2].points.begin(), along.series[2].points.end(),
                        [](const auto& q) { return std::isfinite(q.second) && q.second > 0; }));
    // The tube radius: a level line at the core's value for the tunnel shown.
    const double tube =
        burrow::tunnel::tube_radii(p.tunnels, p.grains, p.excavation, p.parameters.tunnel).front();
    QVERIFY(tube > 0);
    QCOMPARE(along.series[3].points.size(), std::size_t{2});
    for (const auto& q : along.series[3].points)
      QVERIFY(std::abs(q.second - tube * 1e3) < 1e-9);
    const auto& simulation = window.plots()->data(burrow::ui::PlotsPanel::simulation);
    QCOMPARE(simulation.series.front().points.size(), p.simulation_frames.size());
    // Porosity: one point per layer of windows with a value, and the bulk as a vertical line.
    const auto& porosity = window.plots()->data(burrow::ui::PlotsPanel::porosity);
    QCOMPARE(porosity.series.size(), std::size_t{2});
    QCOMPARE(porosity.series[0].points.size(), burrow::porosity_by_height(p.porosity).size());
    QVERIFY(!porosity.series[0].points.empty());
    QCOMPARE(porosity.series[1].points.front().first, p.porosity.bulk);
    QVERIFY(porosity.title.contains(QString::number(p.porosity.bulk, 'f', 3)));
    QTemporaryDir out;
    window.plots()->export_plot(burrow::ui::PlotsPanel::along_tunnel, out.filePath("along.csv"));
    window.plots()->export_plot(burrow::ui::PlotsPanel::along_tunnel, out.filePath("along.svg"));
    window.plots()->export_plot(burrow::ui::PlotsPanel::volumes, out.filePath("volumes.png"));
    QFile csv(out.filePath("along.csv"));
    QVERIFY(csv.open(QIODevice::ReadOnly));
    QCOMPARE(csv.readAll().count('\n'), qsizetype(1 + 3 * p.tunnels.front().samples.size() + 2));
    QFile svg(out.filePath("along.svg"));
    QVERIFY(svg.open(QIODevice::ReadOnly));
    QVERIFY(svg.readAll().contains("<polyline"));
    QVERIFY(!QImage(out.filePath("volumes.png")).isNull());
  }

  void a_knot_drag_is_one_undoable_edit_that_restores_exactly() {
    MainWindow window;
    window.set_interactive(false);
    window.resize(1100, 760);
    window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&window));
    window.open_project(project_path_);
    window.jobs()->wait_for_idle();
    const burrow::Project& p = *window.project();
    QVERIFY(!p.tunnels.empty());
    window.tunnel_panel()->select(p.tunnels.front().id);
    const burrow::Tunnel original = p.tunnels.front();
    const QString metrics_before = window.tunnel_panel()->metrics_label()->text();
    const int commands = window.undo_stack()->index();

    // Programmatic drag: live updates on every move, one command at the end.
    QVERIFY(window.begin_knot_drag(0, 2));
    burrow::Vec3 to = original.knots[2];
    for (int step = 1; step <= 4; ++step) {
      to[0] += 0.5e-3;
      window.drag_knot_to(to);
      QCOMPARE(window.project()->tunnels.front().knots[2], to);
    }
    QVERIFY(window.tunnel_panel()->metrics_label()->text() != metrics_before);
    QCOMPARE(window.undo_stack()->index(), commands);  // nothing pushed while dragging
    window.end_knot_drag();
    QCOMPARE(window.undo_stack()->index(), commands + 1);
    const burrow::Tunnel dragged = window.project()->tunnels.front();
    QCOMPARE(dragged.knots[2], to);
    QVERIFY(dragged.samples != original.samples);
    // The Plots panel follows the edit once its worker has recomputed the tunnel plot.
    window.plots()->wait_for_idle();
    const auto& along = window.plots()->data(burrow::ui::PlotsPanel::along_tunnel);
    QCOMPARE(along.series[0].points.size(), dragged.samples.size());
    for (std::size_t k = 0; k < dragged.samples.size(); ++k)
      QVERIFY(std::abs(along.series[0].points[k].second -
                       dragged.samples[k].digging_angle * 180 / std::numbers::pi) < 1e-9);
    QVERIFY(window.isWindowModified());
    // The knot table shows the moved knot in mm.
    auto* table = window.tunnel_panel()->knot_table();
    QCOMPARE(table->item(2, 0)->text().toDouble(), std::round(to[0] * 1e6) / 1e3);

    window.undo_stack()->undo();
    QVERIFY(window.project()->tunnels.front() == original);
    QCOMPARE(window.tunnel_panel()->metrics_label()->text(), metrics_before);
    window.undo_stack()->redo();
    QVERIFY(window.project()->tunnels.front() == dragged);
    window.undo_stack()->undo();

    // The same with the mouse: press on the knot's handle, move, release.
    window.display_panel()->findChild<QSlider*>("grainOpacity")->setValue(20);
    QVERIFY(wait_for_render(*window.view()));
    vtkRenderer* renderer = window.view()->renderer();
    const auto& k = original.knots[2];
    renderer->SetWorldPoint(k[0], k[1], k[2], 1);
    renderer->WorldToDisplay();
    double d[3];
    renderer->GetDisplayPoint(d);
    const double ratio = window.view()->devicePixelRatioF();
    const int height = window.view()->interactor()->GetSize()[1];
    const QPointF at(d[0] / ratio, (height - 1 - d[1]) / ratio);
    const burrow::Vec3 camera_before = [&] {
      double c[3];
      renderer->GetActiveCamera()->GetPosition(c);
      return burrow::Vec3{c[0], c[1], c[2]};
    }();
    send_mouse(window.view(), QEvent::MouseButtonPress, at, Qt::LeftButton, Qt::LeftButton);
    for (int dx = 5; dx <= 40; dx += 5) {
      send_mouse(window.view(), QEvent::MouseMove, at + QPointF(dx, 0), Qt::NoButton,
                 Qt::LeftButton);
    }
    send_mouse(window.view(), QEvent::MouseButtonRelease, at + QPointF(40, 0), Qt::LeftButton,
               Qt::NoButton);
    QCOMPARE(window.undo_stack()->index(), commands + 1);
    QVERIFY(window.project()->tunnels.front().knots[2] != original.knots[2]);
    double c[3];
    renderer->GetActiveCamera()->GetPosition(c);
    QVERIFY((burrow::Vec3{c[0], c[1], c[2]}) == camera_before);  // the drag moved the knot only
    window.undo_stack()->undo();
    QVERIFY(window.project()->tunnels.front() == original);

    // A locked tunnel refuses edits; locking is itself undoable.
    window.tunnel_panel()->findChild<QCheckBox*>("tunnelLock")->setChecked(true);
    QVERIFY(window.project()->tunnels.front().locked);
    QVERIFY(!window.begin_knot_drag(0, 2));
    window.undo_stack()->undo();
    QVERIFY(!window.project()->tunnels.front().locked);
    // Typing a coordinate in the knot table is an edit too.
    const QString typed = QString::number(original.knots[1][2] * 1e3 + 1.0, 'f', 4);
    table->item(1, 2)->setText(typed);
    QCOMPARE(window.project()->tunnels.front().knots[1][2], typed.toDouble() * 1e-3);
    QCOMPARE(window.project()->tunnels.front().knots[1][0], original.knots[1][0]);
    window.undo_stack()->undo();
    QVERIFY(window.project()->tunnels.front() == original);
  }

  void the_plots_are_computed_on_a_worker_and_the_latest_request_wins() {
    using burrow::ui::PlotsPanel;
    PlotsPanel panel;
    const auto simulated = std::make_shared<const burrow::Project>(
        burrow::io::load_project(project_path_.toStdString()));
    QVERIFY(!simulated->tunnels.empty() && !simulated->simulation_frames.empty());
    panel.show_project(simulated, -1);
    // The request returns before anything is computed: the GUI thread does not wait.
    QVERIFY(panel.computing());
    QVERIFY(panel.data(PlotsPanel::along_tunnel).series.empty());
    panel.wait_for_idle();
    QVERIFY(!panel.computing());
    QCOMPARE(panel.data(PlotsPanel::along_tunnel).series.size(), std::size_t{4});
    QCOMPARE(panel.data(PlotsPanel::simulation).title, QString("Equilibrium per scan"));

    // The same project again (another tunnel selected): only the tunnel plot is computed.
    // Then, while it is, a project without a simulation, and at once another selection in
    // it. The last request replaces the waiting one but must draw all that one would have.
    auto unsimulated = std::make_shared<burrow::Project>(*simulated);
    unsimulated->simulation_frames.clear();
    const int last_id = simulated->tunnels.back().id;
    panel.show_project(simulated, -1);
    panel.show_project(unsimulated, -1);
    panel.show_project(unsimulated, last_id);
    panel.wait_for_idle();
    QCOMPARE(panel.data(PlotsPanel::simulation).title, QString("Not simulated"));
    QCOMPARE(panel.data(PlotsPanel::forces).title, QString("Not simulated"));
    QCOMPARE(panel.data(PlotsPanel::along_tunnel).title, QString("Tunnel %1").arg(last_id));

    // Changed parameters redraw the plots that depend on them (the forces' reach).
    auto farther = std::make_shared<burrow::Project>(*simulated);
    panel.show_project(farther, -1);
    panel.wait_for_idle();
    const auto near_lining = panel.data(PlotsPanel::forces).series.front().points;
    farther->parameters.tunnel.surface_distance_mm *= 2;
    panel.show_project(farther, -1);
    panel.wait_for_idle();
    QVERIFY(panel.data(PlotsPanel::forces).series.front().points != near_lining);
  }

  void a_running_simulation_shows_live_snapshots_and_cancel_leaves_the_project() {
    MainWindow window;
    window.set_interactive(false);
    window.resize(900, 600);
    window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&window));
    window.open_project(project_path_);
    window.jobs()->wait_for_idle();
    burrow::Project slow = *window.project();
    slow.simulation_frames.clear();
    slow.parameters.dem.max_steps_per_frame = 2'000'000;
    slow.parameters.dem.unbalanced_force_tolerance = 0;
    slow.parameters.dem.force_balance_criterion = true;
    window.set_project(slow, {});
    const burrow::Project before = *window.project();
    QSignalSpy live(&window, &MainWindow::live_frame_shown);
    int ticks = 0;
    QTimer ticker;
    QObject::connect(&ticker, &QTimer::timeout, [&ticks] { ++ticks; });
    ticker.start(10);
    window.simulate_excavation();
    QElapsedTimer clock;
    clock.start();
    while (live.count() < 2 && clock.elapsed() < 60000) {
      QApplication::processEvents(QEventLoop::AllEvents, 20);
    }
    QVERIFY2(live.count() >= 2, "no live snapshots in 60 s");
    QVERIFY(window.scene()->live());
    QVERIFY(ticks > 10);  // the GUI thread kept processing events
    QVERIFY(!window.plots()->data(burrow::ui::PlotsPanel::live).series.empty());
    QVERIFY(drawn_pixels(*window.view()) > 1000);
    window.jobs()->cancel();
    window.jobs()->wait_for_idle();
    QVERIFY(*window.project() == before);
    QVERIFY(!window.scene()->live());
  }

  void the_parameters_form_edits_every_parameter_as_one_undoable_edit() {
    MainWindow window;
    window.set_interactive(false);
    window.open_project(project_path_);
    window.jobs()->wait_for_idle();
    const burrow::Parameters before = window.project()->parameters;
    burrow::ui::ParametersDialog dialog(before);
    // One editor per parameter, named by its key, with its unit and bounds.
    std::size_t fields = 0;
    burrow::Parameters probe;
    burrow::visit_parameters(probe, [&](const burrow::ParameterSpec& spec, auto&) {
      ++fields;
      QVERIFY2(dialog.findChild<QWidget*>(
                   QString::fromUtf8(spec.key.data(), static_cast<int>(spec.key.size()))),
               spec.key.data());
    });
    QVERIFY(fields > 30);
    QVERIFY(dialog.parameters() == before);
    auto* spacing = dialog.findChild<QDoubleSpinBox*>("tunnel.knot_spacing_mm");
    QVERIFY(spacing != nullptr);
    spacing->setValue(before.tunnel.knot_spacing_mm + 1.5);
    const burrow::Parameters after = dialog.parameters();
    QCOMPARE(after.tunnel.knot_spacing_mm, before.tunnel.knot_spacing_mm + 1.5);
    QVERIFY(window.set_parameters(after));
    QCOMPARE(window.project()->parameters.tunnel.knot_spacing_mm,
             before.tunnel.knot_spacing_mm + 1.5);
    window.undo_stack()->undo();
    QVERIFY(window.project()->parameters == before);
    // Restore Defaults gives the paper's defaults.
    dialog.show_parameters(burrow::Parameters{});
    QVERIFY(dialog.parameters() == burrow::Parameters{});
  }

  void autosave_writes_unsaved_edits_and_saving_removes_them() {
    QTemporaryDir dir;
    const QString path = dir.filePath("p.burrow");
    QVERIFY(QFile::copy(project_path_, path));
    MainWindow window;
    window.set_interactive(false);
    window.open_project(path);
    window.jobs()->wait_for_idle();
    window.autosave();  // nothing unsaved: nothing written
    window.jobs()->wait_for_idle();
    QVERIFY(!QFileInfo::exists(window.autosave_path()));
    window.rename_project("edited");
    window.autosave();
    window.jobs()->wait_for_idle();
    QCOMPARE(window.autosave_path(), path + ".autosave");
    QVERIFY(QFileInfo::exists(window.autosave_path()));
    QCOMPARE(burrow::io::load_project(window.autosave_path().toStdString()).name,
             std::string("edited"));
    QVERIFY(window.isWindowModified());
    window.save_project();
    window.jobs()->wait_for_idle();
    QVERIFY(!QFileInfo::exists(window.autosave_path()));
    QVERIFY(!window.isWindowModified());
  }

  // Two windows on one project: only the first autosaves; the second's autosave would
  // replace the first's unsaved edits, which a crash of the first would then lose.
  void only_one_window_autosaves_a_project() {
    QTemporaryDir dir;
    const QString path = dir.filePath("p.burrow");
    QVERIFY(QFile::copy(project_path_, path));
    MainWindow first;
    first.set_interactive(false);
    first.open_project(path);
    first.jobs()->wait_for_idle();
    MainWindow second;
    second.set_interactive(false);
    second.open_project(path);
    second.jobs()->wait_for_idle();
    QVERIFY(first.autosaves());
    QVERIFY(!second.autosaves());
    first.rename_project("first's edit");
    first.autosave();
    first.jobs()->wait_for_idle();
    second.rename_project("second's edit");
    second.autosave();
    second.jobs()->wait_for_idle();
    QCOMPARE(burrow::io::load_project(first.autosave_path().toStdString()).name,
             std::string("first's edit"));
  }

 private:
  QTemporaryDir dir_;
  QString project_path_;
};

int main(int argc, char** argv) {
  burrow::scene::enable_threaded_x11();
  VtkView::set_default_surface_format();
  QApplication app(argc, argv);
  QApplication::setOrganizationName("BurrowTests");
  ViewsTest test;
  return QTest::qExec(&test, argc, argv);
}

#include "test_views.moc"
