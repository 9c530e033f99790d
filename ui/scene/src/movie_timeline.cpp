// The excavation in time: at each scan, the grains removed so far, coloured by when they
// went, inside the container outline, with the grains the next scan removes in yellow;
// the camera turns half a circle over the movie.

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkLookupTable.h>
#include <vtkMapper.h>
#include <vtkPolyData.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>

#include <algorithm>

#include "burrow/error.h"
#include "burrow/scene/colour_map.h"
#include "movie_scene.h"

namespace burrow::scene::detail {

namespace {

class TimelineScene final : public MovieScene {
 public:
  TimelineScene(const MovieContext& c, std::size_t frames)
      : c_(c), frames_(frames), scans_(scans_in_range(c.project, c.options)) {
    renderer_ = c.canvas.add_viewport(0, 0, 1, 1, c.options.background);
    const auto& e = c.project.excavation;
    last_ = e.frame_indices.empty() ? 1 : e.frame_indices.back();
    removed_colours_ = make_colour_map(c.options.colour_map, 1, std::max(2, last_));
    removed_ = mesh_actor(vtkNew<vtkPolyData>(), removed_colours_, 1, std::max(2, last_));
    renderer_->AddActor(removed_);
    // White, not the paper's yellow: yellow is the top of the default colour map here.
    vtkNew<vtkLookupTable> white;
    white->SetNumberOfTableValues(1);
    white->SetTableValue(0, 0.97, 0.97, 0.97, 1.0);
    white->Build();
    next_ = mesh_actor(vtkNew<vtkPolyData>(), white, 0, 1);
    renderer_->AddActor(next_);
    if (auto container = container_actor(c.project)) {
      renderer_->AddActor(container);
    }
    // The whole sample, as a faint ghost, gives the scale without hiding the tunnels.
    const auto all = c.meshes.assemble(c.meshes.reference(), {}, {});
    ghost_ = mesh_actor(all, white, 0, 1);
    ghost_->GetMapper()->ScalarVisibilityOff();
    ghost_->GetProperty()->SetColor(0.8, 0.75, 0.65);
    ghost_->GetProperty()->SetOpacity(0.05);
    renderer_->AddActor(ghost_);

    add_colour_bar(renderer_, removed_colours_, "removed at scan", "%.0f",
                   std::min(6, std::max(2, last_)), 0.9, c.options);
    add_title(renderer_, c.options, "excavation");
    add_label(renderer_, "white: removed before the next scan", 2, font_pixels(c.options, 0.024));
    if (c.options.time_label) {
      time_ = add_label(renderer_, "", 1, font_pixels(c.options, 0.03));
    }
    vtkCamera* camera = renderer_->GetActiveCamera();
    camera->SetFocalPoint(0, 0, 0);
    camera->SetPosition(1.0, -1.6, 0.9);
    camera->SetViewUp(0, 0, 1);
    renderer_->ResetCamera();
    camera->GetPosition(start_.data());
  }

  void draw(std::size_t frame) override {
    const std::size_t k = std::min(scans_.size() - 1, frame * scans_.size() / frames_);
    const int scan = scans_[k];
    const int next = next_scan(c_.project, scan);
    const auto& removal = c_.project.excavation.removal_frame;
    const std::size_t n = c_.project.grains.size();
    std::vector<std::uint8_t> gone(n, 0), going(n, 0);
    std::vector<float> when(n, 0);
    for (std::size_t r = 0; r < n && r < removal.size(); ++r) {
      gone[r] = removal[r] >= 0 && removal[r] <= scan ? 1 : 0;
      going[r] = next >= 0 && removal[r] == next ? 1 : 0;
      when[r] = static_cast<float>(std::max(0, removal[r]));
    }
    set_mesh(removed_, c_.meshes.assemble(c_.meshes.reference(), gone, when));
    set_mesh(next_, c_.meshes.assemble(c_.meshes.reference(), going, {}));
    if (time_ != nullptr) {
      time_->SetInput(scan_label(c_.project, scan).c_str());
    }
    orbit_camera(renderer_->GetActiveCamera(), start_, 180.0 * double(frame) / double(frames_));
    renderer_->ResetCameraClippingRange();
  }

 private:
  const MovieContext c_;
  std::size_t frames_;
  std::vector<int> scans_;
  int last_ = 1;
  vtkRenderer* renderer_{};
  vtkSmartPointer<vtkLookupTable> removed_colours_;
  vtkSmartPointer<vtkActor> removed_, next_, ghost_;
  vtkTextActor* time_{};
  std::array<double, 3> start_{};
};

}  // namespace

MovieRecipe timeline_recipe(const Project& project, const RenderOptions& options) {
  if (project.excavation.frame_indices.empty()) {
    throw ParameterError("the timeline movie needs the excavation and '" + project.name +
                         "' has no tracked frames; run burrow-cli track first");
  }
  const std::size_t scans = scans_in_range(project, options).size();
  const std::size_t frames = std::max(scans, frames_for(options, double(scans)));
  return {frames,
          [frames](const MovieContext& c) { return std::make_unique<TimelineScene>(c, frames); }};
}

}  // namespace burrow::scene::detail
