// burrow: the desktop application.
//
//   burrow [PROJECT.burrow]
//   burrow --screenshot OUT.png [--size WxH] [--view V] [PROJECT.burrow]
//          (renders the window, or view V: 3d, slices, section, plots; exits)
//   burrow --measure-fps N [--size WxH] PROJECT.burrow
//          (turns the 3D view's camera through N frames, prints frames per second, exits)
//
// Exit codes: 0 success, 1 user error (a bad project file; a dialog when interactive).

#include <QApplication>
#include <QCommandLineParser>
#include <QElapsedTimer>
#include <QImage>
#include <QSaveFile>
#include <QTimer>
#include <cstdio>
#include <cstdlib>

#include <vtkCamera.h>
#include <vtkRenderer.h>

#include "burrow/scene/explorer_scene.h"
#include "burrow/scene/virtual_display.h"
#include "burrow/ui/job_runner.h"
#include "burrow/ui/main_window.h"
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
  const auto* scene = window.scene();
  std::printf("%d frames in %.2f s: %.2f frames/s; %zu grains drawn, %zu triangles, %dx%d\n",
              frames, seconds, frames / seconds, scene->drawn_grains(), scene->drawn_triangles(),
              view->width(), view->height());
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

  const QStringList args = parser.positionalArguments();
  if (!args.isEmpty()) {
    window.open_project(args.front());
  }
  if (!batch) {
    return QApplication::exec();
  }
  window.jobs()->wait_for_idle();
  if (failed) {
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
    return measure_fps(window, frames);
  }
  return take_screenshot(window, parser.value(screenshot), parser.value(view_option));
}
