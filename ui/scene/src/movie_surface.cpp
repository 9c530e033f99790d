// Movie S2: per scan, the grains on a tunnel's surface — on the left in sand tones with
// those the ants remove before the next scan in yellow, on the right the same grains at
// their simulated positions coloured by the contact force they carry (the sum of contact
// force magnitudes) — under one camera that turns slowly about the tunnel.

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkLookupTable.h>
#include <vtkMapper.h>
#include <vtkPolyData.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>

#include <algorithm>
#include <cmath>

#include "burrow/error.h"
#include "burrow/scene/colour_map.h"
#include "movie_scene.h"

namespace burrow::scene::detail {

namespace {

// Per GrainTable row: Σ |F| over the grain's contacts in `frame` (walls included).
std::vector<float> contact_load(const SimulationFrame& frame, std::size_t rows) {
  std::vector<float> load(rows, 0);
  for (const ContactRecord& k : frame.contacts) {
    const auto f = static_cast<float>(
        std::sqrt(k.force[0] * k.force[0] + k.force[1] * k.force[1] + k.force[2] * k.force[2]));
    if (k.first < rows) {
      load[k.first] += f;
    }
    if (k.second != ContactRecord::wall_contact && k.second < rows) {
      load[k.second] += f;
    }
  }
  return load;
}

// The scans in range after the reference: before the first dig there is no tunnel surface.
std::vector<int> dug_scans(const Project& project, const RenderOptions& options) {
  std::vector<int> scans = scans_in_range(project, options);
  std::erase(scans, 0);
  if (scans.empty()) {
    throw ParameterError("the surface movie shows scans after the reference and --frames " +
                         std::to_string(options.first_frame) + ":" +
                         std::to_string(options.last_frame) + " selects none");
  }
  return scans;
}

class SurfaceScene final : public MovieScene {
 public:
  SurfaceScene(const MovieContext& c, const Tunnel& tunnel, std::size_t frames)
      : c_(c), tunnel_(tunnel), frames_(frames), scans_(dug_scans(c.project, c.options)) {
    const double band = 0.08;
    vtkRenderer* top = c.canvas.add_viewport(0, 1 - band, 1, 1, c.options.background);
    add_title(top, c.options, "tunnel " + std::to_string(tunnel.id) + " surface grains", 4);
    if (c.options.time_label) {
      time_ = add_label(top, "", 5, font_pixels(c.options, 0.03));
    }
    left_ = c.canvas.add_viewport(0, 0, 0.5, 1 - band, c.options.background);
    right_ = c.canvas.add_viewport(0.5, 0, 1, 1 - band, c.options.background);
    right_->SetActiveCamera(left_->GetActiveCamera());
    add_label(left_, "yellow: removed before the next scan", 2, font_pixels(c.options, 0.024));
    add_label(right_, "contact force on each grain", 2, font_pixels(c.options, 0.024));

    palette_ = sand_palette_with(removal_yellow);
    removal_ = mesh_actor(vtkNew<vtkPolyData>(), palette_, 0, 12);
    left_->AddActor(removal_);

    // One force scale for the whole movie: the 98th percentile of surface-grain loads.
    std::vector<float> all;
    for (const auto& f : c.project.simulation_frames) {
      const auto load = contact_load(f, c.project.grains.size());
      for (std::size_t k = 0; k < tunnel.surface_grains.size(); ++k) {
        all.push_back(load[tunnel.surface_grains[k]]);
      }
    }
    std::sort(all.begin(), all.end());
    const double high = all.empty() ? 1.0 : std::max(1e-12, double(all[all.size() * 98 / 100]));
    forces_ = make_colour_map(c.options.colour_map, 0, high);
    force_actor_ = mesh_actor(vtkNew<vtkPolyData>(), forces_, 0, high);
    right_->AddActor(force_actor_);
    add_colour_bar(right_, forces_, "N", "%.1e", 5, 0.86, c.options);

    // Frame every surface grain of the movie, seen from the side and a little above.
    std::array<double, 6> bounds{1e9, -1e9, 1e9, -1e9, 1e9, -1e9};
    const GrainTable& g = c.project.grains;
    for (const std::uint32_t row : tunnel.surface_grains) {
      for (int i = 0; i < 3; ++i) {
        bounds[2 * i] = std::min(bounds[2 * i], g.centroid[row][i] - g.radius[row]);
        bounds[2 * i + 1] = std::max(bounds[2 * i + 1], g.centroid[row][i] + g.radius[row]);
      }
    }
    if (tunnel.surface_grains.empty()) {
      for (const auto& smp : tunnel.samples) {
        for (int i = 0; i < 3; ++i) {
          bounds[2 * i] = std::min(bounds[2 * i], smp.position[i]);
          bounds[2 * i + 1] = std::max(bounds[2 * i + 1], smp.position[i]);
        }
      }
    }
    vtkCamera* camera = left_->GetActiveCamera();
    camera->SetFocalPoint(0, 0, 0);
    camera->SetPosition(1.0, -1.0, 0.5);
    camera->SetViewUp(0, 0, 1);
    left_->ResetCamera(bounds.data());
    camera->GetPosition(start_.data());
  }

  void draw(std::size_t frame) override {
    const std::size_t k = std::min(scans_.size() - 1, frame * scans_.size() / frames_);
    const int scan = scans_[k];
    const int next = next_scan(c_.project, scan);
    const std::size_t n = c_.project.grains.size();
    // The surface grains of this scan (none at the reference scan: nothing is dug yet).
    std::vector<std::uint8_t> surface(n, 0);
    const auto& frames = c_.project.excavation.frame_indices;
    for (std::size_t f = 0; f < frames.size() && f + 1 < tunnel_.surface_offsets.size(); ++f) {
      if (frames[f] == scan) {
        for (auto q = tunnel_.surface_offsets[f]; q < tunnel_.surface_offsets[f + 1]; ++q) {
          surface[tunnel_.surface_grains[q]] = 1;
        }
      }
    }
    const auto& removal = c_.project.excavation.removal_frame;
    std::vector<float> value(n);
    for (std::size_t r = 0; r < n; ++r) {
      value[r] = (next >= 0 && r < removal.size() && removal[r] == next)
                     ? 12.0F
                     : static_cast<float>(r % 12);
    }
    set_mesh(removal_, c_.meshes.assemble(c_.meshes.reference(), surface, value));
    const SimulationFrame* simulated = simulation_at(c_.project, scan);
    if (simulated != nullptr) {
      set_mesh(force_actor_, c_.meshes.assemble(c_.meshes.simulated(*simulated), surface,
                                                contact_load(*simulated, n)));
    } else {
      set_mesh(force_actor_, vtkNew<vtkPolyData>());
    }
    if (time_ != nullptr) {
      time_->SetInput(
          (scan_label(c_.project, scan) + (simulated == nullptr ? " (not simulated)" : ""))
              .c_str());
    }
    orbit_camera(left_->GetActiveCamera(), start_, 90.0 * double(frame) / double(frames_));
    left_->ResetCameraClippingRange();
  }

 private:
  const MovieContext c_;
  const Tunnel& tunnel_;
  std::size_t frames_;
  std::vector<int> scans_;
  vtkRenderer* left_{};
  vtkRenderer* right_{};
  vtkSmartPointer<vtkLookupTable> palette_, forces_;
  vtkSmartPointer<vtkActor> removal_, force_actor_;
  vtkTextActor* time_{};
  std::array<double, 3> start_{};
};

}  // namespace

MovieRecipe surface_recipe(const Project& project, const RenderOptions& options) {
  const Tunnel& t = chosen_tunnel(project, options, "surface");
  if (project.simulation_frames.empty()) {
    throw ParameterError("the surface movie shows contact forces and '" + project.name +
                         "' has no simulation frames; run burrow-cli simulate first");
  }
  const std::size_t scans = dug_scans(project, options).size();
  const std::size_t frames = std::max(scans, frames_for(options, double(scans)));
  return {frames, [&t, frames](const MovieContext& c) {
            return std::make_unique<SurfaceScene>(c, t, frames);
          }};
}

}  // namespace burrow::scene::detail
