#pragma once
// A render window of a fixed pixel size that never appears on screen, split into
// viewports, read back as RGB frames: what movies and stills are drawn on. Needs an X
// display (VirtualDisplay provides one).

#include <vtkSmartPointer.h>

#include <array>
#include <cstdint>
#include <vector>

class vtkRenderWindow;
class vtkRenderer;

namespace burrow::scene {

using Colour = std::array<double, 3>;  ///< RGB in [0, 1]

class OffscreenCanvas {
 public:
  /// Throws Error when no OpenGL context can be created on the display.
  OffscreenCanvas(int width, int height);
  ~OffscreenCanvas();
  OffscreenCanvas(const OffscreenCanvas&) = delete;
  OffscreenCanvas& operator=(const OffscreenCanvas&) = delete;

  /// A renderer covering [x0, x1] × [y0, y1] of the canvas (fractions, y up), with FXAA.
  vtkRenderer* add_viewport(double x0, double y0, double x1, double y1, const Colour& background);
  /// Renders every viewport and returns width·height·3 bytes, RGB, rows top to bottom.
  [[nodiscard]] std::vector<std::uint8_t> render();

  [[nodiscard]] vtkRenderWindow* window() const;
  [[nodiscard]] int width() const { return width_; }
  [[nodiscard]] int height() const { return height_; }

 private:
  vtkSmartPointer<vtkRenderWindow> window_;
  std::vector<vtkSmartPointer<vtkRenderer>> renderers_;
  int width_, height_;
};

}  // namespace burrow::scene
