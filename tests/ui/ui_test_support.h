#pragma once
// What the widget tests share: waiting for a view to draw, counting drawn pixels, and
// sending mouse events.

#include <QApplication>
#include <QElapsedTimer>
#include <QImage>
#include <QMouseEvent>
#include <cstdlib>

#include "burrow/ui/vtk_view.h"

namespace burrow::ui::testing {

/// Asks `view` to draw and waits until its render count passes `after` (or the timeout).
inline bool wait_for_render(VtkView& view, int after, int timeout_ms = 15000) {
  view.request_render();
  QElapsedTimer clock;
  clock.start();
  while (view.render_count() <= after && clock.elapsed() < timeout_ms) {
    QApplication::processEvents(QEventLoop::AllEvents, 20);
  }
  return view.render_count() > after;
}

/// Every other pixel of `image` that differs from `background` by more than `tolerance`
/// (sum over the channels).
inline int differing_pixels(const QImage& image, QRgb background, int tolerance = 24) {
  int count = 0;
  for (int y = 0; y < image.height(); y += 2) {
    for (int x = 0; x < image.width(); x += 2) {
      const QRgb p = image.pixel(x, y);
      if (std::abs(qRed(p) - qRed(background)) + std::abs(qGreen(p) - qGreen(background)) +
              std::abs(qBlue(p) - qBlue(background)) >
          tolerance) {
        ++count;
      }
    }
  }
  return count;
}

inline void send_mouse(QWidget* w, QEvent::Type type, QPointF pos, Qt::MouseButton button,
                       Qt::MouseButtons buttons) {
  QMouseEvent event(type, pos, w->mapToGlobal(pos), button, buttons, Qt::NoModifier);
  QApplication::sendEvent(w, &event);
}

}  // namespace burrow::ui::testing
