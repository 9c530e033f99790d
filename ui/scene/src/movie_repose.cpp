// Movie S4: the angle-of-repose measurement. On the left the pile with the vertical section
// plane turning about its axis; on the right that section: the centroids near the plane,
// their convex hull and the least-squares line on each flank, with the angles.

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkLookupTable.h>
#include <vtkMapper.h>
#include <vtkPlaneSource.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkTextActor.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "burrow/analysis/angle_of_repose.h"
#include "burrow/error.h"
#include "movie_scene.h"

namespace burrow::scene::detail {

namespace {

constexpr double degrees = 180 / std::numbers::pi;

class ReposeScene final : public MovieScene {
 public:
  ReposeScene(const MovieContext& c, std::vector<Vec3> centroids, GrainPoses poses,
              analysis::ReposeMeasurement measurement, std::size_t frames)
      : c_(c), centroids_(std::move(centroids)), m_(std::move(measurement)), frames_(frames) {
    const double band = 0.08;
    vtkRenderer* top = c.canvas.add_viewport(0, 1 - band, 1, 1, c.options.background);
    add_title(top, c.options, "angle of repose", 4);
    std::array<char, 96> text{};
    std::snprintf(text.data(), text.size(), "mean %.1f° ± %.1f° over %zu flanks",
                  m_.mean_angle_rad * degrees, m_.std_angle_rad * degrees, m_.flanks);
    add_label(top, text.data(), 5, font_pixels(c.options, 0.03));
    pile_ = c.canvas.add_viewport(0, 0, 0.5, 1 - band, c.options.background);
    section_ = c.canvas.add_viewport(0.5, 0, 1, 1 - band, c.options.background);
    palette_ = sand_palette();
    pile_->AddActor(mesh_actor(c.meshes.assemble(poses, {}, sand_values(poses.present.size())),
                               palette_, 0, 11));
    plane_ = plain_actor({0.3, 0.85, 1.0});
    plane_->GetProperty()->SetOpacity(0.35);
    pile_->AddActor(plane_);
    vtkCamera* camera = pile_->GetActiveCamera();
    const double h = m_.top_z - m_.base_z;
    camera->SetFocalPoint(m_.axis_xy[0], m_.axis_xy[1], m_.base_z + 0.4 * h);
    camera->SetPosition(m_.axis_xy[0] + 2.5 * h, m_.axis_xy[1] - 3.5 * h, m_.base_z + 2.2 * h);
    camera->SetViewUp(0, 0, 1);
    pile_->ResetCamera();

    points_ = plain_actor({0.93, 0.8, 0.55});
    points_->GetProperty()->SetPointSize(std::max(3.0, c.options.height / 150.0));
    hull_ = plain_actor({0.9, 0.9, 0.9});
    hull_->GetProperty()->SetLineWidth(2);
    flanks_ = plain_actor({1.0, 0.35, 0.25});
    flanks_->GetProperty()->SetLineWidth(3);
    for (auto* a : {points_.Get(), hull_.Get(), flanks_.Get()}) {
      section_->AddActor(a);
    }
    angles_ = add_label(section_, "", 2, font_pixels(c.options, 0.028));
    // The section drawn in the x–z plane (x = s), seen from −y, parallel projection.
    double reach = 0;
    for (const Vec3& p : centroids_) {
      reach = std::max(reach, std::hypot(p[0] - m_.axis_xy[0], p[1] - m_.axis_xy[1]));
    }
    vtkCamera* flat = section_->GetActiveCamera();
    flat->ParallelProjectionOn();
    flat->SetFocalPoint(0, 0, m_.base_z + 0.5 * h);
    flat->SetPosition(0, -1, m_.base_z + 0.5 * h);
    flat->SetViewUp(0, 0, 1);
    const double aspect = (0.5 * c.options.width) / ((1 - band) * c.options.height);
    flat->SetParallelScale(1.1 * std::max(0.6 * h, reach / aspect));
    flat->SetClippingRange(0.5, 1.5);
    reach_ = reach;
  }

  void draw(std::size_t frame) override {
    const double azimuth = std::numbers::pi * double(frame) / double(frames_);
    analysis::ReposeOptions options;
    options.slab_half_width_m = m_.slab_half_width_m;
    options.axis_xy = m_.axis_xy;
    const analysis::ReposeSection s = analysis::repose_section(centroids_, m_, azimuth, options);

    // The plane in the 3D view: a vertical rectangle through the axis.
    vtkNew<vtkPlaneSource> plane;
    const double ex = std::cos(azimuth), ey = std::sin(azimuth);
    const double r = 1.1 * reach_, h = m_.top_z - m_.base_z;
    const double z0 = m_.base_z - 0.05 * h, z1 = m_.top_z + 0.1 * h;
    plane->SetOrigin(m_.axis_xy[0] - r * ex, m_.axis_xy[1] - r * ey, z0);
    plane->SetPoint1(m_.axis_xy[0] + r * ex, m_.axis_xy[1] + r * ey, z0);
    plane->SetPoint2(m_.axis_xy[0] - r * ex, m_.axis_xy[1] - r * ey, z1);
    plane->Update();
    set_mesh(plane_, plane->GetOutput());

    vtkNew<vtkPoints> p;
    vtkNew<vtkCellArray> verts;
    for (const auto& q : s.points) {
      verts->InsertNextCell(1);
      verts->InsertCellPoint(p->InsertNextPoint(q[0], 0, q[1]));
    }
    vtkNew<vtkPolyData> cloud;
    cloud->SetPoints(p);
    cloud->SetVerts(verts);
    set_mesh(points_, cloud);

    vtkNew<vtkPoints> hp;
    vtkNew<vtkCellArray> hl;
    if (s.hull.size() >= 3) {
      hl->InsertNextCell(static_cast<vtkIdType>(s.hull.size() + 1));
      for (std::size_t k = 0; k <= s.hull.size(); ++k) {
        const auto& q = s.hull[k % s.hull.size()];
        hl->InsertCellPoint(hp->InsertNextPoint(q[0], -0.001, q[1]));
      }
    }
    vtkNew<vtkPolyData> hull;
    hull->SetPoints(hp);
    hull->SetLines(hl);
    set_mesh(hull_, hull);

    vtkNew<vtkPoints> fp;
    vtkNew<vtkCellArray> fl;
    std::string text;
    for (int side = 0; side < 2; ++side) {
      if (!std::isfinite(s.angle_rad[side]) || s.slope[side] == 0) {
        continue;
      }
      // The fitted line over the flank's height band.
      const double za = m_.base_z + options.lower_fraction * h;
      const double zb = m_.base_z + options.upper_fraction * h;
      fl->InsertNextCell(2);
      for (const double z : {za, zb}) {
        const double x = (z - s.intercept[side]) / s.slope[side];
        fl->InsertCellPoint(fp->InsertNextPoint(x, -0.002, z));
      }
      std::array<char, 48> a{};
      std::snprintf(a.data(), a.size(), "%s %.1f°", side == 0 ? "left" : "right",
                    s.angle_rad[side] * degrees);
      text += (text.empty() ? "" : "   ") + std::string(a.data());
    }
    vtkNew<vtkPolyData> flanks;
    flanks->SetPoints(fp);
    flanks->SetLines(fl);
    set_mesh(flanks_, flanks);
    std::array<char, 48> az{};
    std::snprintf(az.data(), az.size(), "section at %.0f°:  ", azimuth * degrees);
    angles_->SetInput((az.data() + text).c_str());
    pile_->ResetCameraClippingRange();
  }

 private:
  const MovieContext c_;
  std::vector<Vec3> centroids_;
  analysis::ReposeMeasurement m_;
  std::size_t frames_;
  double reach_ = 0;
  vtkRenderer* pile_{};
  vtkRenderer* section_{};
  vtkSmartPointer<vtkLookupTable> palette_;
  vtkSmartPointer<vtkActor> plane_, points_, hull_, flanks_;
  vtkTextActor* angles_{};
};

}  // namespace

MovieRecipe repose_recipe(const Project& project, const RenderOptions& options) {
  // The pile: the last simulation frame when there is one (burrow-cli repose writes it),
  // else the grains as segmented.
  std::vector<Vec3> centroids;
  if (!project.simulation_frames.empty()) {
    centroids = project.simulation_frames.back().position;
  } else {
    centroids = project.grains.centroid;
  }
  const analysis::ReposeMeasurement m = analysis::measure_angle_of_repose(centroids);
  if (m.flanks == 0) {
    throw ParameterError("the repose movie found no flank to fit in '" + project.name +
                         "'; expected a pile of grains (burrow-cli repose makes one)");
  }
  const std::size_t frames = frames_for(options, 6.0);
  return {frames, [centroids, m, frames](const MovieContext& c) {
            GrainPoses poses = c.project.simulation_frames.empty()
                                   ? c.meshes.reference()
                                   : c.meshes.simulated(c.project.simulation_frames.back());
            return std::make_unique<ReposeScene>(c, centroids, std::move(poses), m, frames);
          }};
}

}  // namespace burrow::scene::detail
