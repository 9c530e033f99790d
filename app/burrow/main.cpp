// burrow: the desktop application.
//
//   burrow [PROJECT.burrow]
//   burrow --screenshot OUT.png [--size WxH] [--view V] [PROJECT.burrow]
//          (renders the window, or view V: 3d, slices, section, plots; exits)
//   burrow --measure-fps N [--size WxH] PROJECT.burrow
//   with --scan N --colour-by WHAT --removed HOW --force-chains --opacity F --tunnel ID:
//          what the 3D view shows (the Display panel's choices)
//          (turns the 3D view's camera through N frames, prints frames per second, exits)
//
// Exit codes: 0 success, 1 user error (a bad project file; a dialog when interactive).

#include <QApplication>
#include <QCommandLineParser>
#include <QElapsedTimer>
#include <QImage>
#include <QSaveFile>
#include <QTimer>
#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>

#include <vtkCamera.h>
#include <vtkRenderer.h>

#include "burrow/error.h"
#include "burrow/scene/explorer_scene.h"
#include "burrow/scene/virtual_display.h"
#include "burrow/ui/job_runner.h"
#include "burrow/ui/main_window.h"
#include "burrow/ui/plots_panel.h"
#include "burrow/ui/vtk_view.h"
#include "burrow/version.h"

namespace {

// Debian's VTK uses a GLX-only GLEW, which fails on native Wayland.
void prefer_xcb_on_wayland() {
  const char* platform = std::getenv("QT_QPA_PLATFORM");
  const char* wayland = std::getenv("WAYLAND_DISPLAY");
  if ((platform == nullptr || *platform == '\0') && wayland != nullptr && *wayland != '\0') {
    setenv("QT_QPA_PLATFORM", "xcb", 1);
  }
}

// Waits until `view` has drawn once more (or 20 s passed).
void wait_for_render(burrow::ui::VtkView* view) {
  const int before = view->render_count();
  view->request_render();
  QElapsedTimer clock;
  clock.start();
  while (view->render_count() <= before && clock.elapsed() < 20000) {
    QApplication::processEvents(QEventLoop::AllEvents, 20);
  }
}

// Renders the window (or one of its views) into a PNG once every view has drawn.
int take_screenshot(burrow::ui::MainWindow& window, const QString& out, const QString& view_name) {
  QWidget* target = window.show_view(view_name);
  if (target == nullptr) {
    std::fprintf(stderr,
                 "burrow: error: --view '%s'; expected window, 3d, slices, section or plots\n",
                 view_name.toLocal8Bit().constData());
    return 1;
  }
  // A view raised just now may start a job (the slices load their scan).
  QApplication::processEvents();
  window.jobs()->wait_for_idle();
  window.plots()->wait_for_idle();
  for (auto* view : window.findChildren<burrow::ui::VtkView*>()) {
    if (view->isVisible()) {
      wait_for_render(view);
      if (!view->context_error().isEmpty()) {
        std::fprintf(stderr, "burrow: warning: %s\n",
                     view->context_error().toLocal8Bit().constData());
      }
    }
  }
  const QImage image = target->grab().toImage();
  QSaveFile file(out);
  if (!file.open(QIODevice::WriteOnly) || !image.save(&file, "PNG") || !file.commit()) {
    std::fprintf(stderr, "burrow: error: cannot write screenshot '%s': %s\n",
                 out.toLocal8Bit().constData(), file.errorString().toLocal8Bit().constData());
    return 1;
  }
  return 0;
}

// The Display settings the options ask for, on top of the window's current ones. Throws
// ParameterError for a value out of range.
burrow::scene::ExplorerSettings display_settings(burrow::ui::MainWindow& window,
                                                 const QCommandLineParser& parser,
                                                 const std::array<QCommandLineOption, 6>& o) {
  burrow::scene::ExplorerSettings s = window.scene()->settings();
  const auto number = [&](const QCommandLineOption& option, double low, double high) {
    bool ok = false;
    const double v = parser.value(option).toDouble(&ok);
    if (!ok || !(v >= low && v <= high)) {
      throw burrow::ParameterError("--" + option.names().front().toStdString() + " '" +
                                   parser.value(option).toStdString() + "'; expected " +
                                   std::to_string(low) + " to " + std::to_string(high));
    }
    return v;
  };
  if (parser.isSet(o[0])) {
    s.scan = static_cast<int>(number(o[0], 0, 1e6));
    const auto times = burrow::scene::time_line(*window.project());
    if (std::find(times.begin(), times.end(), s.scan) == times.end()) {
      throw burrow::ParameterError("--scan " + std::to_string(s.scan) +
                                   ": the project has scans 0 to " + std::to_string(times.back()));
    }
  }
  if (parser.isSet(o[1])) {
    s.colouring = burrow::scene::parse_colouring(parser.value(o[1]).toStdString());
  }
  if (parser.isSet(o[2])) {
    const QString how = parser.value(o[2]);
    if (how == "hide") {
      s.removed = burrow::scene::RemovedGrains::hide;
    } else if (how == "ghost") {
      s.removed = burrow::scene::RemovedGrains::ghost;
    } else if (how == "highlight") {
      s.removed = burrow::scene::RemovedGrains::highlight;
    } else {
      throw burrow::ParameterError("--removed '" + how.toStdString() +
                                   "'; expected hide, ghost or highlight");
    }
  }
  s.show_force_chains = s.show_force_chains || parser.isSet(o[3]);
  if (parser.isSet(o[4])) {
    s.grain_opacity = number(o[4], 0.05, 1);
  }
  if (parser.isSet(o[5])) {
    s.selected_tunnel = static_cast<int>(number(o[5], 0, 1e9));
    const auto& tunnels = window.project()->tunnels;
    if (std::none_of(tunnels.begin(), tunnels.end(),
                     [&](const burrow::Tunnel& t) { return t.id == s.selected_tunnel; })) {
      throw burrow::ParameterError("--tunnel " + std::to_string(s.selected_tunnel) +
                                   ": the project has no such tunnel");
    }
  }
  return s;
}

// The 3D view's interaction speed: the camera turned by 360°/N per frame, each frame
// rendered (and finished) before the next, as a drag would.
int measure_fps(burrow::ui::MainWindow& window, int frames) {
  auto* view = window.view();
  wait_for_render(view);
  vtkCamera* camera = view->renderer()->GetActiveCamera();
  QElapsedTimer clock;
  clock.start();
  for (int k = 0; k < frames; ++k) {
    camera->Azimuth(360.0 / frames);
    wait_for_render(view);
  }
  const double seconds = clock.nsecsElapsed() * 1e-9;
  auto* scene = window.scene();
  // As while a drag turns the camera: the coarse grains when there are many triangles.
  scene->set_interacting(true);
  wait_for_render(view);
  double moving_fps = 0;
  if (scene->showing_coarse()) {
    QElapsedTimer moving;
    moving.start();
    for (int k = 0; k < frames; ++k) {
      camera->Azimuth(360.0 / frames);
      wait_for_render(view);
    }
    moving_fps = frames / (moving.nsecsElapsed() * 1e-9);
  }
  scene->set_interacting(false);
  if (moving_fps > 0) {
    std::printf("while moving (one icosahedron per grain): %.2f frames/s\n", moving_fps);
  }
  std::printf(
      "%d frames in %.2f s: %.2f frames/s; %zu grains drawn (%zu buried ones skipped), %zu "
      "triangles, %dx%d\n",
      frames, seconds, frames / seconds, scene->drawn_grains(), scene->culled_grains(),
      scene->drawn_triangles(), view->width(), view->height());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // Movies render off screen on the job thread while the view draws on this one.
  burrow::scene::enable_threaded_x11();
  prefer_xcb_on_wayland();
  burrow::ui::VtkView::set_default_surface_format();
  QApplication app(argc, argv);
  QApplication::setApplicationName("Burrow");
  QApplication::setOrganizationName("Burrow");
  QApplication::setApplicationVersion(burrow::version_string);
  QApplication::setDesktopFileName("org.burrow.Burrow");

  QCommandLineParser parser;
  parser.setApplicationDescription("Burrow: ant tunnelling mechanics from time-lapse X-ray CT");
  parser.addHelpOption();
  parser.addVersionOption();
  const QCommandLineOption screenshot({"s", "screenshot"},
                                      "Render the main window to FILE (PNG) and exit.", "FILE");
  const QCommandLineOption size("size", "Window size for --screenshot (default 1280x800).", "WxH",
                                "1280x800");
  const QCommandLineOption view_option(
      "view", "What --screenshot pictures: window (default), 3d, slices, section or plots.", "VIEW",
      "window");
  const QCommandLineOption fps_option(
      "measure-fps", "Turn the 3D view's camera through N frames, print frames/s and exit.", "N");
  // What the 3D view shows: the Display panel's choices, for batch pictures.
  const QCommandLineOption scan_option("scan", "The scan shown (0: the reference scan).", "N");
  const QCommandLineOption colour_option(
      "colour-by", "grain, removal-frame, volume, contact-force, coordination or porosity.",
      "WHAT");
  const QCommandLineOption removed_option("removed", "Removed grains: hide, ghost or highlight.",
                                          "HOW");
  const QCommandLineOption chains_option("force-chains", "Draw the force chains.");
  const QCommandLineOption opacity_option("opacity", "Grain opacity, 0.05–1.", "F");
  const QCommandLineOption tunnel_option("tunnel", "Select this tunnel (its knots as handles).",
                                         "ID");
  for (const auto* o : {&scan_option, &colour_option, &removed_option, &chains_option,
                        &opacity_option, &tunnel_option}) {
    parser.addOption(*o);
  }
  const QCommandLineOption detail_option(
      "detail", "Grain mesh detail, cells per grain radius (2–8; default: by grain count).", "N");
  parser.addOption(detail_option);
  parser.addOption(screenshot);
  parser.addOption(size);
  parser.addOption(view_option);
  parser.addOption(fps_option);
  parser.addPositionalArgument("project", "A .burrow project to open.", "[PROJECT]");
  parser.process(app);

  burrow::ui::MainWindow window;
  const bool measure = parser.isSet(fps_option);
  const bool batch = parser.isSet(screenshot) || measure;
  window.set_interactive(!batch);
  if (batch) {
    const QStringList wh = parser.value(size).split('x');
    bool ok_w = false, ok_h = false;
    const int w = wh.size() == 2 ? wh[0].toInt(&ok_w) : 0;
    const int h = wh.size() == 2 ? wh[1].toInt(&ok_h) : 0;
    if (!ok_w || !ok_h || w < 64 || h < 64 || w > 8192 || h > 8192) {
      std::fprintf(stderr, "burrow: error: --size '%s' is not WxH with 64 ≤ W, H ≤ 8192\n",
                   parser.value(size).toLocal8Bit().constData());
      return 1;
    }
    window.resize(w, h);
  }
  bool failed = false;
  QObject::connect(&window, &burrow::ui::MainWindow::error_reported, [&failed] { failed = true; });
  window.show();

  if (parser.isSet(detail_option)) {
    bool ok = false;
    const int cells = parser.value(detail_option).toInt(&ok);
    if (!ok || cells < 2 || cells > 8) {
      std::fprintf(stderr, "burrow: error: --detail '%s'; expected 2 to 8 cells per grain radius\n",
                   parser.value(detail_option).toLocal8Bit().constData());
      return 1;
    }
    window.set_mesh_detail(cells, false);
  }
  const QStringList args = parser.positionalArguments();
  QElapsedTimer opening;
  opening.start();
  if (!args.isEmpty()) {
    window.open_project(args.front());
  }
  const std::array<QCommandLineOption, 6> display_options{
      scan_option, colour_option, removed_option, chains_option, opacity_option, tunnel_option};
  if (!batch) {
    // The display options apply once the project is open.
    bool applied = false;
    QObject::connect(window.jobs(), &burrow::ui::JobRunner::finished, &window, [&] {
      if (applied || window.project()->grains.size() == 0) {
        return;
      }
      applied = true;
      try {
        window.set_display(display_settings(window, parser, display_options));
      } catch (const burrow::Error& e) {
        std::fprintf(stderr, "burrow: warning: %s\n", e.what());
      }
    });
    return QApplication::exec();
  }
  window.jobs()->wait_for_idle();
  const double open_seconds = opening.nsecsElapsed() * 1e-9;
  if (failed) {
    return 1;
  }
  try {
    window.set_display(display_settings(window, parser, display_options));
  } catch (const burrow::Error& e) {
    std::fprintf(stderr, "burrow: error: %s\n", e.what());
    return 1;
  }
  if (measure) {
    bool ok = false;
    const int frames = parser.value(fps_option).toInt(&ok);
    if (!ok || frames < 1 || frames > 100000) {
      std::fprintf(stderr, "burrow: error: --measure-fps '%s' is not a frame count (1–100000)\n",
                   parser.value(fps_option).toLocal8Bit().constData());
      return 1;
    }
    std::printf("opened in %.2f s (loading and meshing %zu grains)\n", open_seconds,
                window.project()->grains.size());
    // A scan the slice views load next must not share the CPU with the measurement.
    QApplication::processEvents();
    window.jobs()->wait_for_idle();
    return measure_fps(window, frames);
  }
  return take_screenshot(window, parser.value(screenshot), parser.value(view_option));
}
