// The ant's view: the camera rides the tunnel's spline from its mouth, looks along it (or
// at a point ahead), keeps a parallel-transported up vector (no flips), and carries its
// light with it. The sand is the state at the last scan shown, so the tunnel is open.

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkLight.h>
#include <vtkLookupTable.h>
#include <vtkMapper.h>
#include <vtkPolyData.h>
#include <vtkRenderer.h>
#include <vtkTextActor.h>

#include <cmath>
#include <cstdio>

#include "burrow/error.h"
#include "burrow/tunnel/camera_path.h"
#include "movie_scene.h"

namespace burrow::scene::detail {

namespace {

class FlythroughScene final : public MovieScene {
 public:
  FlythroughScene(const MovieContext& c, std::vector<tunnel::CameraPose> poses, int tunnel_id)
      : poses_(std::move(poses)) {
    renderer_ = c.canvas.add_viewport(0, 0, 1, 1, c.options.background);
    const int scan = scans_in_range(c.project, c.options).back();
    palette_ = sand_palette();
    const auto mesh = c.meshes.assemble(c.meshes.reference(), present_at(c.project, scan),
                                        sand_values(c.project.grains.size()));
    renderer_->AddActor(mesh_actor(mesh, palette_, 0, 11));
    // A headlight: the light sits at the camera and turns with it.
    vtkNew<vtkLight> light;
    light->SetLightTypeToHeadlight();
    light->SetIntensity(1.0);
    renderer_->AutomaticLightCreationOff();
    renderer_->AddLight(light);
    renderer_->LightFollowCameraOn();
    vtkCamera* camera = renderer_->GetActiveCamera();
    camera->SetViewAngle(75);
    add_title(renderer_, c.options, "tunnel " + std::to_string(tunnel_id) + " flythrough");
    if (c.options.time_label) {
      where_ = add_label(renderer_, "", 1, font_pixels(c.options, 0.03));
    }
  }

  void draw(std::size_t frame) override {
    const tunnel::CameraPose& p = poses_[frame];
    vtkCamera* camera = renderer_->GetActiveCamera();
    camera->SetPosition(p.position[0], p.position[1], p.position[2]);
    const double ahead = 0.005;
    camera->SetFocalPoint(p.position[0] + ahead * p.forward[0],
                          p.position[1] + ahead * p.forward[1],
                          p.position[2] + ahead * p.forward[2]);
    camera->SetViewUp(p.up[0], p.up[1], p.up[2]);
    // Inside the sand the automatic range would clip the nearest grains.
    camera->SetClippingRange(2e-5, 0.2);
    if (where_ != nullptr) {
      std::array<char, 64> text{};
      std::snprintf(text.data(), text.size(), "%.1f mm along · digging %.0f°", p.arc_length * 1e3,
                    std::asin(std::min(1.0, std::abs(p.forward[2]))) * 180 / 3.14159265358979);
      where_->SetInput(text.data());
    }
  }

 private:
  std::vector<tunnel::CameraPose> poses_;
  vtkRenderer* renderer_{};
  vtkSmartPointer<vtkLookupTable> palette_;
  vtkTextActor* where_{};
};

}  // namespace

MovieRecipe flythrough_recipe(const Project& project, const RenderOptions& options) {
  (void)scans_in_range(project, options);
  const Tunnel& t = chosen_tunnel(project, options, "flythrough");
  const double length = t.samples.back().arc_length;
  // The step per frame from the speed, or from the duration when one is given.
  const double step = options.duration_s > 0
                          ? length / std::max(1.0, options.duration_s * options.fps - 1)
                          : options.speed_mm_s * 1e-3 / options.fps;
  auto poses = tunnel::flythrough_path(t, step, options.look_ahead_mm * 1e-3);
  const std::size_t frames = poses.size();
  const int id = t.id;
  return {frames, [poses = std::move(poses), id](const MovieContext& c) {
            return std::make_unique<FlythroughScene>(c, poses, id);
          }};
}

}  // namespace burrow::scene::detail
