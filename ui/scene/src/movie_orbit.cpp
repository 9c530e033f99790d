// The turntable: the sample at one scan, the camera circling it once about z.

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkLookupTable.h>
#include <vtkMapper.h>
#include <vtkPolyData.h>
#include <vtkRenderer.h>
#include <vtkTextActor.h>

#include <cmath>
#include <numbers>

#include "burrow/error.h"
#include "movie_scene.h"

namespace burrow::scene::detail {

namespace {

class OrbitScene final : public MovieScene {
 public:
  OrbitScene(const MovieContext& c, std::size_t frames) : frames_(frames) {
    renderer_ = c.canvas.add_viewport(0, 0, 1, 1, c.options.background);
    const int scan = scans_in_range(c.project, c.options).back();
    const auto present = present_at(c.project, scan);
    const auto values = sand_values(c.project.grains.size());
    const auto mesh = c.meshes.assemble(c.meshes.reference(), present, values);
    palette_ = sand_palette();
    renderer_->AddActor(mesh_actor(mesh, palette_, 0, 11));
    if (auto container = container_actor(c.project)) {
      renderer_->AddActor(container);
    }
    add_title(renderer_, c.options, c.project.name.empty() ? "sample" : c.project.name);
    if (c.options.time_label) {
      add_label(renderer_, scan_label(c.project, scan), 1, font_pixels(c.options, 0.03));
    }
    vtkCamera* camera = renderer_->GetActiveCamera();
    camera->SetFocalPoint(0, 0, 0);
    camera->SetPosition(1.0, -1.6, 0.9);
    camera->SetViewUp(0, 0, 1);
    renderer_->ResetCamera();
    camera->Zoom(1.15);
    camera->GetPosition(start_.data());
  }

  // Frame i from the start pose alone, so a still of any frame matches the movie's.
  void draw(std::size_t frame) override {
    orbit_camera(renderer_->GetActiveCamera(), start_, 360.0 * double(frame) / double(frames_));
    renderer_->ResetCameraClippingRange();
  }

 private:
  std::size_t frames_;
  vtkRenderer* renderer_{};
  vtkSmartPointer<vtkLookupTable> palette_;
  std::array<double, 3> start_{};
};

}  // namespace

MovieRecipe orbit_recipe(const Project& project, const RenderOptions& options) {
  (void)scans_in_range(project, options);  // refuses an empty range now, not after meshing
  const std::size_t frames = frames_for(options, 8.0);
  return {frames,
          [frames](const MovieContext& c) { return std::make_unique<OrbitScene>(c, frames); }};
}

}  // namespace burrow::scene::detail
