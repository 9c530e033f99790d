#pragma once
// A display for off-screen rendering. Debian's VTK renders through GLX only (no EGL, no
// OSMesa; notes/platform.md), so batch rendering on a machine without a screen needs an X
// server: when DISPLAY is unset this starts a private Xvfb (Mesa's llvmpipe draws into it)
// and stops it again when the object goes away.

#include <sys/types.h>

#include <memory>
#include <string>

namespace burrow::scene {

class VirtualDisplay {
 public:
  /// The display to render on: nullptr when DISPLAY already names a reachable X server;
  /// otherwise a started Xvfb with a `width`×`height`×24 screen, DISPLAY pointing at it for
  /// the life of the returned object. `-displayfd` lets Xvfb pick a free display number,
  /// so concurrent renders never collide (xvfb-run -a can). Throws Error when DISPLAY names
  /// a server that cannot be opened, or Xvfb is not installed or does not start.
  [[nodiscard]] static std::unique_ptr<VirtualDisplay> ensure(int width, int height);

  ~VirtualDisplay();
  VirtualDisplay(const VirtualDisplay&) = delete;
  VirtualDisplay& operator=(const VirtualDisplay&) = delete;

  [[nodiscard]] const std::string& name() const { return name_; }  ///< e.g. ":99"

 private:
  VirtualDisplay(pid_t pid, std::string name) : pid_(pid), name_(std::move(name)) {}
  pid_t pid_;
  std::string name_;
};

/// Makes Xlib safe for rendering windows on several threads (XInitThreads). An app that
/// renders movies on a worker thread while its GUI draws calls this first thing in main,
/// before any X connection is opened.
void enable_threaded_x11();

/// True when an X server answers on the display that DISPLAY names.
[[nodiscard]] bool x_display_reachable();

}  // namespace burrow::scene
