#include "burrow/ui/vtk_view.h"

#include <vtkCamera.h>
#include <vtkCommand.h>
#include <vtkInteractorStyleTrackballCamera.h>
#include <vtkOpenGLFramebufferObject.h>
#include <vtkOpenGLState.h>
#include <vtkRendererCollection.h>
#include <QKeyEvent>
#include <QMouseEvent>
#include <QOpenGLContext>
#include <QOpenGLExtraFunctions>
#include <QSurfaceFormat>
#include <QTimer>
#include <QWheelEvent>
#include <cmath>

namespace burrow::ui {

namespace {

// VTK compares X11 keysym names.
const char* keysym_of(int key) {
  switch (key) {
    case Qt::Key_Backspace:
      return "BackSpace";
    case Qt::Key_Tab:
      return "Tab";
    case Qt::Key_Return:
    case Qt::Key_Enter:
      return "Return";
    case Qt::Key_Escape:
      return "Escape";
    case Qt::Key_Space:
      return "space";
    case Qt::Key_Delete:
      return "Delete";
    case Qt::Key_Left:
      return "Left";
    case Qt::Key_Up:
      return "Up";
    case Qt::Key_Right:
      return "Right";
    case Qt::Key_Down:
      return "Down";
    case Qt::Key_PageUp:
      return "Prior";
    case Qt::Key_PageDown:
      return "Next";
    case Qt::Key_Home:
      return "Home";
    case Qt::Key_End:
      return "End";
    case Qt::Key_Insert:
      return "Insert";
    case Qt::Key_Shift:
      return "Shift_L";
    case Qt::Key_Control:
      return "Control_L";
    case Qt::Key_Alt:
      return "Alt_L";
    case Qt::Key_Plus:
      return "plus";
    case Qt::Key_Minus:
      return "minus";
    default:
      return nullptr;
  }
}

}  // namespace

VtkView::VtkView(QWidget* parent) : QOpenGLWidget(parent) {
  setFocusPolicy(Qt::StrongFocus);
  setMouseTracking(true);
  setUpdateBehavior(QOpenGLWidget::NoPartialUpdate);
  setMinimumSize(64, 64);

  // VTK may not render until the widget's context exists (initializeGL).
  window_->SetReadyForRendering(false);
  window_->SetFrameBlitModeToNoBlit();
  window_->SetOwnContext(0);
  window_->SetIsDirect(1);
  window_->SetSupportsOpenGL(1);
  window_->SetMultiSamples(4);  // Qt has no multisampling; VTK does it in its own FBO
  window_->AddRenderer(renderer_);
  window_->AddObserver(vtkCommand::WindowMakeCurrentEvent, this, &VtkView::on_make_current);
  window_->AddObserver(vtkCommand::WindowIsCurrentEvent, this, &VtkView::on_is_current);

  interactor_->SetRenderWindow(window_);
  // Renders from interaction become repaint requests; paintGL does the rendering.
  interactor_->EnableRenderOff();
  interactor_->SetTimerEventResetsTimer(false);
  interactor_->AddObserver(vtkCommand::RenderEvent, this, &VtkView::on_render_request);
  interactor_->AddObserver(vtkCommand::CreateTimerEvent, this, &VtkView::on_create_timer);
  interactor_->AddObserver(vtkCommand::DestroyTimerEvent, this, &VtkView::on_destroy_timer);
  vtkNew<vtkInteractorStyleTrackballCamera> style;
  interactor_->SetInteractorStyle(style);
  interactor_->Initialize();

  renderer_->SetBackground(0.11, 0.12, 0.14);
  renderer_->SetBackground2(0.32, 0.34, 0.38);
  renderer_->GradientBackgroundOn();
}

VtkView::~VtkView() {
  makeCurrent();
  release_graphics();
  doneCurrent();
}

void VtkView::set_default_surface_format() {
  QSurfaceFormat format;
  format.setRenderableType(QSurfaceFormat::OpenGL);
  format.setVersion(3, 2);
  format.setProfile(QSurfaceFormat::CoreProfile);
  format.setSwapBehavior(QSurfaceFormat::DoubleBuffer);
  format.setRedBufferSize(8);
  format.setGreenBufferSize(8);
  format.setBlueBufferSize(8);
  format.setAlphaBufferSize(8);
  format.setDepthBufferSize(24);
  format.setStencilBufferSize(0);
  format.setSamples(0);
  QSurfaceFormat::setDefaultFormat(format);
}

vtkRenderer* VtkView::renderer() const {
  return renderer_.Get();
}
vtkGenericOpenGLRenderWindow* VtkView::render_window() const {
  return window_.Get();
}
vtkGenericRenderWindowInteractor* VtkView::interactor() const {
  return interactor_.Get();
}

void VtkView::request_render() {
  update();
}

void VtkView::reset_camera() {
  renderer_->ResetCamera();
  request_render();
}

bool VtkView::context_ready() const {
  return gl_initialized_ && context() != nullptr && context()->isValid();
}

void VtkView::on_make_current(vtkObject*, unsigned long, void*) {
  // Make the widget's own context current on its own surface; QOpenGLWidget::makeCurrent
  // would also rebind Qt's framebuffer behind VTK's back.
  if (context() != nullptr) {
    context()->makeCurrent(context()->surface());
  }
}

void VtkView::on_is_current(vtkObject*, unsigned long, void* call_data) {
  *static_cast<bool*>(call_data) =
      context() != nullptr && QOpenGLContext::currentContext() == context();
}

void VtkView::on_render_request(vtkObject*, unsigned long, void*) {
  if (!painting_) {
    update();
  }
}

void VtkView::on_create_timer(vtkObject*, unsigned long, void*) {
  const int platform_id = next_timer_id_++;
  auto* timer = new QTimer(this);
  timer->setInterval(static_cast<int>(interactor_->GetTimerEventDuration()));
  connect(timer, &QTimer::timeout, this, [this, platform_id] {
    int vtk_id = interactor_->GetVTKTimerId(platform_id);
    interactor_->InvokeEvent(vtkCommand::TimerEvent, &vtk_id);
    if (interactor_->IsOneShotTimer(vtk_id)) {
      interactor_->DestroyTimer(vtk_id);
    }
  });
  timers_[platform_id] = timer;
  interactor_->SetTimerEventPlatformId(platform_id);
  timer->start();
}

void VtkView::on_destroy_timer(vtkObject*, unsigned long, void*) {
  const int platform_id = interactor_->GetTimerEventPlatformId();
  if (auto it = timers_.find(platform_id); it != timers_.end()) {
    it->second->stop();
    it->second->deleteLater();
    timers_.erase(it);
  }
}

void VtkView::initializeGL() {
  if (context() == nullptr || !context()->isValid()) {
    context_error_ = tr("No valid OpenGL context: the 3D view is unavailable.");
    return;
  }
  const QSurfaceFormat format = context()->format();
  if (format.majorVersion() * 10 + format.minorVersion() < 32) {
    context_error_ = tr("OpenGL %1.%2 found; the 3D view needs OpenGL 3.2 or newer.")
                         .arg(format.majorVersion())
                         .arg(format.minorVersion());
    return;
  }
  // Qt recreates the context when the widget is re-parented to another window.
  connect(
      context(), &QOpenGLContext::aboutToBeDestroyed, this,
      [this] {
        makeCurrent();
        release_graphics();
      },
      Qt::DirectConnection);
  vtkOpenGLState* state = window_->GetState();
  state->Reset();
  state->vtkglDepthFunc(GL_LEQUAL);
  window_->SetReadyForRendering(true);
  window_->OpenGLInitContext();
  gl_initialized_ = true;
  resizeGL(width(), height());
}

void VtkView::release_graphics() {
  if (gl_initialized_) {
    window_->Finalize();
    window_->SetReadyForRendering(false);
    gl_initialized_ = false;
  }
}

void VtkView::resizeGL(int width, int height) {
  const double ratio = devicePixelRatioF();
  const int w = static_cast<int>(width * ratio + 0.5);
  const int h = static_cast<int>(height * ratio + 0.5);
  interactor_->UpdateSize(w, h);  // also sizes the render window
  window_->SetDPI(static_cast<int>(72 * ratio));
}

void VtkView::paintGL() {
  auto* gl = context() != nullptr ? context()->extraFunctions() : nullptr;
  if (!context_ready() || gl == nullptr) {
    if (gl != nullptr) {
      gl->glClearColor(0.2f, 0.2f, 0.2f, 1.0f);
      gl->glClear(GL_COLOR_BUFFER_BIT);
    }
    return;
  }
  painting_ = true;
  vtkOpenGLState* state = window_->GetState();
  state->Reset();
  state->Push();
  state->vtkglDepthFunc(GL_LEQUAL);
  window_->Render();
  ++render_count_;
  // A render may have made another context current.
  makeCurrent();

  // Blit VTK's display framebuffer into the widget's framebuffer.
  const int target_w = static_cast<int>(width() * devicePixelRatioF() + 0.5);
  const int target_h = static_cast<int>(height() * devicePixelRatioF() + 0.5);
  gl->glBindFramebuffer(GL_DRAW_FRAMEBUFFER, defaultFramebufferObject());
  const GLenum buffers[] = {GL_COLOR_ATTACHMENT0};
  gl->glDrawBuffers(1, buffers);
  const bool scissor = gl->glIsEnabled(GL_SCISSOR_TEST) == GL_TRUE;
  if (scissor) {
    state->vtkglDisable(GL_SCISSOR_TEST);
    gl->glDisable(GL_SCISSOR_TEST);
  }
  int* source_size = window_->GetRenderFramebuffer()->GetLastSize();
  window_->BlitDisplayFramebuffer(0, 0, 0, source_size[0], source_size[1], 0, 0, target_w, target_h,
                                  GL_COLOR_BUFFER_BIT, GL_LINEAR);
  // VTK leaves alpha at 0; Qt would then treat the frame as transparent.
  GLboolean mask[4];
  gl->glGetBooleanv(GL_COLOR_WRITEMASK, mask);
  GLfloat clear[4];
  gl->glGetFloatv(GL_COLOR_CLEAR_VALUE, clear);
  gl->glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_TRUE);
  gl->glClearColor(0, 0, 0, 1);
  gl->glViewport(0, 0, target_w, target_h);
  gl->glClear(GL_COLOR_BUFFER_BIT);
  gl->glColorMask(mask[0], mask[1], mask[2], mask[3]);
  gl->glClearColor(clear[0], clear[1], clear[2], clear[3]);
  if (scissor) {
    state->vtkglEnable(GL_SCISSOR_TEST);
    gl->glEnable(GL_SCISSOR_TEST);
  }
  state->Pop();
  painting_ = false;
  Q_EMIT frame_rendered();
}

std::array<int, 2> VtkView::display_point(const QPointF& position) const {
  const double ratio = devicePixelRatioF();
  const QPointF p = position * ratio;
  const int height = interactor_->GetSize()[1];  // as SetEventInformationFlipY flips
  return {static_cast<int>(p.x() + 1e-5), height - static_cast<int>(p.y() + 1e-5) - 1};
}

void VtkView::forward_mouse(QMouseEvent* event, unsigned long vtk_event) {
  if (interactor_->GetEnabled() == 0) {
    return;
  }
  const double ratio = devicePixelRatioF();
  const QPointF p = event->position() * ratio;
  const auto modifiers = event->modifiers();
  interactor_->SetEventInformationFlipY(
      static_cast<int>(p.x() + 1e-5), static_cast<int>(p.y() + 1e-5),
      (modifiers & Qt::ControlModifier) ? 1 : 0, (modifiers & Qt::ShiftModifier) ? 1 : 0, 0,
      event->type() == QEvent::MouseButtonDblClick ? 1 : 0);
  interactor_->SetAltKey((modifiers & Qt::AltModifier) ? 1 : 0);
  interactor_->InvokeEvent(vtk_event, event);
}

void VtkView::mousePressEvent(QMouseEvent* event) {
  if (input_filter_ && input_filter_(event)) {
    event->accept();
    return;
  }
  switch (event->button()) {
    case Qt::LeftButton:
      forward_mouse(event, vtkCommand::LeftButtonPressEvent);
      break;
    case Qt::MiddleButton:
      forward_mouse(event, vtkCommand::MiddleButtonPressEvent);
      break;
    case Qt::RightButton:
      forward_mouse(event, vtkCommand::RightButtonPressEvent);
      break;
    default:
      break;
  }
}

void VtkView::mouseReleaseEvent(QMouseEvent* event) {
  if (input_filter_ && input_filter_(event)) {
    event->accept();
    return;
  }
  switch (event->button()) {
    case Qt::LeftButton:
      forward_mouse(event, vtkCommand::LeftButtonReleaseEvent);
      break;
    case Qt::MiddleButton:
      forward_mouse(event, vtkCommand::MiddleButtonReleaseEvent);
      break;
    case Qt::RightButton:
      forward_mouse(event, vtkCommand::RightButtonReleaseEvent);
      break;
    default:
      break;
  }
}

void VtkView::mouseDoubleClickEvent(QMouseEvent* event) {
  if (input_filter_ && input_filter_(event)) {
    event->accept();
    return;
  }
  switch (event->button()) {
    case Qt::LeftButton:
      forward_mouse(event, vtkCommand::LeftButtonDoubleClickEvent);
      break;
    case Qt::MiddleButton:
      forward_mouse(event, vtkCommand::MiddleButtonDoubleClickEvent);
      break;
    case Qt::RightButton:
      forward_mouse(event, vtkCommand::RightButtonDoubleClickEvent);
      break;
    default:
      break;
  }
}

void VtkView::mouseMoveEvent(QMouseEvent* event) {
  if (input_filter_ && input_filter_(event)) {
    event->accept();
    return;
  }
  forward_mouse(event, vtkCommand::MouseMoveEvent);
}

void VtkView::wheelEvent(QWheelEvent* event) {
  if (input_filter_ && input_filter_(event)) {
    event->accept();
    return;
  }
  const double ratio = devicePixelRatioF();
  const QPointF p = event->position() * ratio;
  interactor_->SetEventInformationFlipY(static_cast<int>(p.x() + 1e-5),
                                        static_cast<int>(p.y() + 1e-5),
                                        (event->modifiers() & Qt::ControlModifier) ? 1 : 0,
                                        (event->modifiers() & Qt::ShiftModifier) ? 1 : 0);
  const int delta =
      event->angleDelta().y() != 0 ? event->angleDelta().y() : event->angleDelta().x();
  if (delta > 0) {
    interactor_->InvokeEvent(vtkCommand::MouseWheelForwardEvent, event);
  } else if (delta < 0) {
    interactor_->InvokeEvent(vtkCommand::MouseWheelBackwardEvent, event);
  }
  event->accept();
}

void VtkView::forward_key(QKeyEvent* event, bool press) {
  const QString text = event->text();
  const char ascii = text.isEmpty() ? '\0' : text.at(0).toLatin1();
  const char* keysym = keysym_of(event->key());
  std::string keysym_text;
  if (keysym == nullptr && ascii >= 0x21 && ascii <= 0x7e) {
    keysym_text.assign(1, ascii);
    keysym = keysym_text.c_str();
  }
  const auto modifiers = event->modifiers();
  interactor_->SetKeyEventInformation(
      (modifiers & Qt::ControlModifier) ? 1 : 0, (modifiers & Qt::ShiftModifier) ? 1 : 0, ascii,
      event->isAutoRepeat() ? 1 : 0, keysym != nullptr ? keysym : "None");
  interactor_->SetAltKey((modifiers & Qt::AltModifier) ? 1 : 0);
  if (press) {
    interactor_->InvokeEvent(vtkCommand::KeyPressEvent, event);
    if (ascii != '\0') {
      interactor_->InvokeEvent(vtkCommand::CharEvent, event);
    }
  } else {
    interactor_->InvokeEvent(vtkCommand::KeyReleaseEvent, event);
  }
}

void VtkView::keyPressEvent(QKeyEvent* event) {
  forward_key(event, true);
}
void VtkView::keyReleaseEvent(QKeyEvent* event) {
  forward_key(event, false);
}

void VtkView::enterEvent(QEnterEvent* event) {
  interactor_->InvokeEvent(vtkCommand::EnterEvent, event);
  QOpenGLWidget::enterEvent(event);
}

void VtkView::leaveEvent(QEvent* event) {
  interactor_->InvokeEvent(vtkCommand::LeaveEvent, event);
  QOpenGLWidget::leaveEvent(event);
}

}  // namespace burrow::ui
