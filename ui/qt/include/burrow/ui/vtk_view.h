#pragma once
// A VTK render window hosted in a Qt 6 QOpenGLWidget.
//
// Debian's QVTKOpenGLNativeWidget is built for Qt 5, so Burrow hosts a
// vtkGenericOpenGLRenderWindow itself (notes/platform.md): the widget owns the context,
// VTK renders into its own framebuffer inside paintGL, and the result is blitted into
// the widget's framebuffer. Rendering is on demand: interaction and `request_render()`
// schedule a repaint instead of rendering immediately.

#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkGenericRenderWindowInteractor.h>
#include <vtkNew.h>
#include <vtkRenderer.h>
#include <QOpenGLWidget>
#include <QString>
#include <array>
#include <functional>
#include <map>

class QInputEvent;
class QTimer;

namespace burrow::ui {

class VtkView : public QOpenGLWidget {
  Q_OBJECT

 public:
  explicit VtkView(QWidget* parent = nullptr);
  ~VtkView() override;

  /// Sets the OpenGL 3.2 core, RGBA8, depth-24 format VTK needs. Call before QApplication.
  static void set_default_surface_format();

  [[nodiscard]] vtkRenderer* renderer() const;
  [[nodiscard]] vtkGenericOpenGLRenderWindow* render_window() const;
  [[nodiscard]] vtkGenericRenderWindowInteractor* interactor() const;

  /// Schedules a render of the scene at the next paint.
  void request_render();
  /// Resets the camera to show everything, then renders.
  void reset_camera();
  /// Empty until initializeGL failed; then a human-readable reason.
  [[nodiscard]] const QString& context_error() const { return context_error_; }
  /// Number of completed VTK renders (tests use it to wait for a frame).
  [[nodiscard]] int render_count() const { return render_count_; }

  /// The display pixel VTK uses for a widget position: device pixels, y up.
  [[nodiscard]] std::array<int, 2> display_point(const QPointF& position) const;
  /// Sees every mouse and wheel event before VTK's interactor does; returning true
  /// consumes it (a knot drag, a click that places a cursor, a wheel that steps slices).
  using InputFilter = std::function<bool(QInputEvent*)>;
  void set_input_filter(InputFilter filter) { input_filter_ = std::move(filter); }

 Q_SIGNALS:
  void frame_rendered();

 protected:
  void initializeGL() override;
  void resizeGL(int width, int height) override;
  void paintGL() override;

  void mousePressEvent(QMouseEvent* event) override;
  void mouseReleaseEvent(QMouseEvent* event) override;
  void mouseDoubleClickEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  void wheelEvent(QWheelEvent* event) override;
  void keyPressEvent(QKeyEvent* event) override;
  void keyReleaseEvent(QKeyEvent* event) override;
  void enterEvent(QEnterEvent* event) override;
  void leaveEvent(QEvent* event) override;

 private:
  void on_make_current(vtkObject*, unsigned long, void*);
  void on_is_current(vtkObject*, unsigned long, void* call_data);
  void on_render_request(vtkObject*, unsigned long, void*);
  void on_create_timer(vtkObject*, unsigned long, void*);
  void on_destroy_timer(vtkObject*, unsigned long, void* call_data);
  void forward_mouse(QMouseEvent* event, unsigned long vtk_event);
  void forward_key(QKeyEvent* event, bool press);
  void release_graphics();
  [[nodiscard]] bool context_ready() const;

  vtkNew<vtkGenericOpenGLRenderWindow> window_;
  vtkNew<vtkRenderer> renderer_;
  vtkNew<vtkGenericRenderWindowInteractor> interactor_;
  std::map<int, QTimer*> timers_;  ///< platform timer id → timer
  int next_timer_id_{1};
  QString context_error_;
  bool gl_initialized_{false};
  bool painting_{false};
  int render_count_{0};
  InputFilter input_filter_;
};

}  // namespace burrow::ui
