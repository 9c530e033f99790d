#include "burrow/scene/offscreen_canvas.h"

#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkUnsignedCharArray.h>

#include <algorithm>
#include <cstring>
#include <string>

#include "burrow/error.h"

namespace burrow::scene {

OffscreenCanvas::OffscreenCanvas(int width, int height)
    : window_(vtkSmartPointer<vtkRenderWindow>::New()), width_(width), height_(height) {
  window_->SetOffScreenRendering(1);
  window_->SetSize(width, height);
  window_->SetMultiSamples(0);  // FXAA per renderer instead: cheap under llvmpipe
  window_->SetAlphaBitPlanes(0);
}

vtkRenderWindow* OffscreenCanvas::window() const {
  return window_.Get();
}

OffscreenCanvas::~OffscreenCanvas() {
  renderers_.clear();
  window_->Finalize();
}

vtkRenderer* OffscreenCanvas::add_viewport(double x0, double y0, double x1, double y1,
                                           const Colour& background) {
  auto renderer = vtkSmartPointer<vtkRenderer>::New();
  renderer->SetViewport(x0, y0, x1, y1);
  renderer->SetBackground(background[0], background[1], background[2]);
  renderer->UseFXAAOn();
  window_->AddRenderer(renderer);
  renderers_.push_back(renderer);
  return renderer;
}

std::vector<std::uint8_t> OffscreenCanvas::render() {
  window_->Render();
  if (window_->GetNeverRendered() != 0) {
    throw Error("off-screen rendering failed: no OpenGL context (" + std::to_string(width_) + "x" +
                std::to_string(height_) + ")");
  }
  vtkNew<vtkUnsignedCharArray> pixels;
  window_->GetPixelData(0, 0, width_ - 1, height_ - 1, 0, pixels, 0);
  const auto row = static_cast<std::size_t>(width_) * 3;
  std::vector<std::uint8_t> rgb(row * static_cast<std::size_t>(height_));
  if (static_cast<std::size_t>(pixels->GetNumberOfValues()) != rgb.size()) {
    throw Error("off-screen rendering read back " + std::to_string(pixels->GetNumberOfValues()) +
                " bytes; expected " + std::to_string(rgb.size()));
  }
  // VTK's rows run bottom to top.
  const std::uint8_t* source = pixels->GetPointer(0);
  for (int y = 0; y < height_; ++y) {
    std::memcpy(rgb.data() + static_cast<std::size_t>(y) * row,
                source + static_cast<std::size_t>(height_ - 1 - y) * row, row);
  }
  return rgb;
}

}  // namespace burrow::scene
