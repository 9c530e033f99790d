// Movie S1: a tunnel's cross sections, from its end nearest the container top to the
// other, one panel per scan. In each panel the sand of a one-grain-thick slab behind the
// section plane (grains cut open by the plane), the grains removed before the next scan in
// yellow, the removed-grain centroids near the plane with their convex hull and the
// tunnel radius as a circle, and the contact branch vectors near the plane with width and
// colour by force.

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkLookupTable.h>
#include <vtkMapper.h>
#include <vtkPlane.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkTextActor.h>
#include <vtkTubeFilter.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "burrow/error.h"
#include "burrow/scene/colour_map.h"
#include "burrow/tunnel/camera_path.h"
#include "burrow/tunnel/cross_section.h"
#include "movie_scene.h"

namespace burrow::scene::detail {

namespace {

Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dot(const Vec3& a, const Vec3& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
Vec3 along(const Vec3& o, double s, const Vec3& d) {
  return {o[0] + s * d[0], o[1] + s * d[1], o[2] + s * d[2]};
}

double median(std::vector<double> v) {
  if (v.empty()) {
    return 0;
  }
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

struct Panel {
  int scan = 0;
  int next = -1;
  const SimulationFrame* simulation = nullptr;
  std::vector<std::uint8_t> present;
  vtkRenderer* renderer = nullptr;
  vtkSmartPointer<vtkActor> grains, outline, centroids, forces;
  vtkSmartPointer<vtkPlane> front, back;
};

class CrossSectionScene final : public MovieScene {
 public:
  CrossSectionScene(const MovieContext& c, const Tunnel& tunnel, std::vector<TunnelSample> path,
                    std::size_t frames)
      : c_(c), path_(std::move(path)), frames_(frames) {
    const GrainTable& g = c.project.grains;
    grain_radius_ = median(g.equivalent_radius);
    for (std::size_t r = 0; r < g.size(); ++r) {
      max_radius_ = std::max(max_radius_, std::max(g.radius[r], g.equivalent_radius[r]));
    }
    double widest = 0;
    for (const auto& s : path_) {
      widest = std::max(widest, s.radius);
    }
    view_half_height_ = std::max(6 * grain_radius_, 2.5 * widest);
    slab_ = 2 * grain_radius_;
    half_width_ = c.project.parameters.tunnel.cross_section_half_width_mm * 1e-3;

    std::vector<Vec3> positions, tangents;
    for (const auto& s : path_) {
      positions.push_back(s.position);
      tangents.push_back(s.tangent);
    }
    up_ = tunnel::parallel_transport_up(positions, tangents, Vec3{0, 0, 1});

    palette_ = sand_palette_with(removal_yellow);

    // Forces: one scale for the whole movie, so panels and frames compare.
    double f_max = 0;
    for (const auto& f : c.project.simulation_frames) {
      std::vector<double> magnitudes;
      for (const auto& k : f.contacts) {
        magnitudes.push_back(std::sqrt(dot(k.force, k.force)));
      }
      if (!magnitudes.empty()) {
        std::sort(magnitudes.begin(), magnitudes.end());
        f_max = std::max(f_max, magnitudes[magnitudes.size() * 99 / 100]);
      }
    }
    force_scale_ = f_max > 0 ? f_max : 1;
    force_colours_ = make_colour_map(c.options.colour_map, 0, tube_radius(force_scale_));

    const std::vector<int> scans = scans_in_range(c.project, c.options);
    const double band = 0.08;  // top strip for the title
    const double aspect = double(c.options.width) / (c.options.height * (1 - band));
    const auto n = static_cast<int>(scans.size());
    const int columns = std::max(1, static_cast<int>(std::ceil(std::sqrt(n * aspect))));
    const int rows = (n + columns - 1) / columns;
    // Behind the grid, so cells a partial last row leaves empty have the background too.
    c.canvas.add_viewport(0, 0, 1, 1, c.options.background);
    vtkRenderer* top = c.canvas.add_viewport(0, 1 - band, 1, 1, c.options.background);
    add_title(top, c.options, "tunnel " + std::to_string(tunnel.id) + " cross sections", 4);
    where_ = add_label(top, "", 5, font_pixels(c.options, 0.03));
    for (int k = 0; k < n; ++k) {
      const int col = k % columns, row = k / columns;
      const double x0 = double(col) / columns, x1 = double(col + 1) / columns;
      const double y1 = (1 - band) * (1 - double(row) / rows);
      const double y0 = (1 - band) * (1 - double(row + 1) / rows);
      Panel p;
      p.scan = scans[k];
      p.next = next_scan(c.project, p.scan);
      p.simulation = simulation_at(c.project, p.scan);
      p.present = present_at(c.project, p.scan);
      p.renderer = c.canvas.add_viewport(x0, y0, x1, y1, c.options.background);
      p.front = vtkSmartPointer<vtkPlane>::New();
      p.back = vtkSmartPointer<vtkPlane>::New();
      p.grains = mesh_actor(vtkNew<vtkPolyData>(), palette_, 0, 12);
      p.grains->GetMapper()->AddClippingPlane(p.front);
      p.grains->GetMapper()->AddClippingPlane(p.back);
      // The inside of a grain cut open by the plane: its back faces, darker.
      vtkNew<vtkProperty> inside;
      inside->SetColor(0.35, 0.3, 0.22);
      p.grains->SetBackfaceProperty(inside);
      p.renderer->AddActor(p.grains);
      p.outline = plain_actor({0.95, 0.95, 0.95}, 2.0);
      p.centroids = plain_actor({0.3, 0.85, 1.0}, 1.0);
      p.centroids->GetProperty()->SetPointSize(std::max(3.0, c.options.height / 180.0));
      p.centroids->GetProperty()->SetRepresentationToPoints();
      p.renderer->AddActor(p.outline);
      p.renderer->AddActor(p.centroids);
      p.forces = plain_actor({1, 1, 1}, 1.0);
      vtkPolyDataMapper::SafeDownCast(p.forces->GetMapper())->SetLookupTable(force_colours_);
      p.forces->GetMapper()->SetScalarRange(0, tube_radius(force_scale_));
      p.forces->GetMapper()->ScalarVisibilityOn();
      p.renderer->AddActor(p.forces);
      std::string label = scan_label(c.project, p.scan);
      if (p.simulation == nullptr && !c.project.simulation_frames.empty()) {
        label += " (not simulated)";
      }
      add_label(p.renderer, label, 2, font_pixels(c.options, 0.022 * std::min(1.0, 2.0 / rows)));
      vtkCamera* camera = p.renderer->GetActiveCamera();
      camera->ParallelProjectionOn();
      camera->SetParallelScale(view_half_height_);
      panels_.push_back(std::move(p));
    }
  }

  void draw(std::size_t frame) override {
    const std::size_t i = std::min(path_.size() - 1, frame * path_.size() / frames_);
    const TunnelSample& s = path_[i];
    const Vec3& t = s.tangent;
    const Vec3& up = up_[i];
    const Vec3 right = cross(t, up);
    const double epsilon = 0.05 * grain_radius_;  // overlays just in front of the plane
    const Vec3 overlay_origin = along(s.position, -epsilon, t);
    std::array<char, 96> text{};
    std::snprintf(text.data(), text.size(), "%.1f mm from the top end · digging %.0f°",
                  std::abs(s.arc_length - path_.front().arc_length) * 1e3,
                  s.digging_angle * 180 / std::numbers::pi);
    where_->SetInput(text.data());

    // Grains whose reference centroid can reach into the visible slab.
    const GrainTable& g = c_.project.grains;
    const double reach = max_radius_;
    const double half_diagonal = view_half_height_ * std::hypot(1.0, 2.0);
    std::vector<std::uint8_t> near(g.size(), 0);
    for (std::size_t r = 0; r < g.size(); ++r) {
      const Vec3 d{g.centroid[r][0] - s.position[0], g.centroid[r][1] - s.position[1],
                   g.centroid[r][2] - s.position[2]};
      const double depth = dot(d, t);
      const double lateral = std::sqrt(std::max(0.0, dot(d, d) - depth * depth));
      near[r] = depth > -reach && depth < slab_ + reach && lateral < half_diagonal + reach;
    }
    for (Panel& p : panels_) {
      std::vector<std::uint8_t> select(g.size(), 0);
      std::vector<float> value(g.size(), 0);
      std::vector<Vec3> removed_centroids;
      for (std::size_t r = 0; r < g.size(); ++r) {
        select[r] = near[r] && p.present[r];
        const std::int32_t gone = c_.project.excavation.removal_frame.empty()
                                      ? -1
                                      : c_.project.excavation.removal_frame[r];
        value[r] = (p.next >= 0 && gone == p.next) ? 12.0F : static_cast<float>(r % 12);
        if (gone >= 0 && gone <= p.scan) {
          removed_centroids.push_back(g.centroid[r]);
        }
      }
      set_mesh(p.grains, c_.meshes.assemble(c_.meshes.reference(), select, value));
      p.front->SetOrigin(s.position.data());
      p.front->SetNormal(t.data());
      const Vec3 back_origin = along(s.position, slab_, t);
      p.back->SetOrigin(back_origin.data());
      p.back->SetNormal(-t[0], -t[1], -t[2]);

      // The section of this tunnel's removed grains so far: projected centroids, hull,
      // radius. Only grains within the tunnel analysis's reach (four half-widths) of the
      // centreline point count, so a neighbouring tunnel crossing the plane stays out.
      const double reach_of_tunnel = 4 * half_width_;
      std::vector<tunnel::Point2> in_plane;
      for (const Vec3& x : removed_centroids) {
        const Vec3 d{x[0] - s.position[0], x[1] - s.position[1], x[2] - s.position[2]};
        const double u = dot(d, right), v = dot(d, up);
        if (std::abs(dot(d, t)) <= half_width_ && std::hypot(u, v) <= reach_of_tunnel) {
          in_plane.push_back({u, v});
        }
      }
      const auto to_world = [&](const tunnel::Point2& q) {
        return Vec3{overlay_origin[0] + q[0] * right[0] + q[1] * up[0],
                    overlay_origin[1] + q[0] * right[1] + q[1] * up[1],
                    overlay_origin[2] + q[0] * right[2] + q[1] * up[2]};
      };
      vtkNew<vtkPoints> points;
      vtkNew<vtkCellArray> lines, vertices;
      for (const auto& q : in_plane) {
        const Vec3 w = to_world(q);
        vertices->InsertNextCell(1);
        vertices->InsertCellPoint(points->InsertNextPoint(w.data()));
      }
      vtkNew<vtkPolyData> centroid_points;
      centroid_points->SetPoints(points);
      centroid_points->SetVerts(vertices);
      set_mesh(p.centroids, centroid_points);

      vtkNew<vtkPoints> outline_points;
      const auto hull = tunnel::convex_hull(in_plane);
      const tunnel::CrossSection section = tunnel::planar_section(in_plane);
      if (hull.size() >= 3) {
        lines->InsertNextCell(static_cast<vtkIdType>(hull.size() + 1));
        for (std::size_t k = 0; k <= hull.size(); ++k) {
          const Vec3 w = to_world(hull[k % hull.size()]);
          lines->InsertCellPoint(outline_points->InsertNextPoint(w.data()));
        }
      }
      if (section.radius > 0) {
        const int segments = 64;
        lines->InsertNextCell(segments + 1);
        for (int k = 0; k <= segments; ++k) {
          const double a = 2 * std::numbers::pi * k / segments;
          const Vec3 w = to_world({section.centre[0] + section.radius * std::cos(a),
                                   section.centre[1] + section.radius * std::sin(a)});
          lines->InsertCellPoint(outline_points->InsertNextPoint(w.data()));
        }
      }
      vtkNew<vtkPolyData> outline;
      outline->SetPoints(outline_points);
      outline->SetLines(lines);
      set_mesh(p.outline, outline);

      draw_forces(p, s, right, up, overlay_origin);

      vtkCamera* camera = p.renderer->GetActiveCamera();
      const Vec3 eye = along(s.position, -0.1, t);
      camera->SetPosition(eye.data());
      camera->SetFocalPoint(s.position.data());
      camera->SetViewUp(up.data());
      camera->SetClippingRange(0.05, 0.1 + slab_ + 2 * reach);
    }
  }

 private:
  [[nodiscard]] double tube_radius(double force) const {
    return 0.25 * grain_radius_ * std::min(1.5, force / force_scale_);
  }

  // Branch vectors of contacts whose point lies within a grain radius of the plane,
  // projected onto it, as tubes whose radius (and colour) grows with the force.
  void draw_forces(Panel& p, const TunnelSample& s, const Vec3& right, const Vec3& up,
                   const Vec3& origin) {
    std::vector<Vec3> a, b;
    std::vector<float> radius;
    if (p.simulation != nullptr) {
      const SimulationFrame& f = *p.simulation;
      std::vector<std::int64_t> body_of_row(c_.project.grains.size(), -1);
      for (std::size_t k = 0; k < f.grain_rows.size(); ++k) {
        if (f.grain_rows[k] < body_of_row.size()) {
          body_of_row[f.grain_rows[k]] = static_cast<std::int64_t>(k);
        }
      }
      const auto project = [&](const Vec3& x) {
        const Vec3 d{x[0] - s.position[0], x[1] - s.position[1], x[2] - s.position[2]};
        const double u = dot(d, right), v = dot(d, up);
        return Vec3{origin[0] + u * right[0] + v * up[0], origin[1] + u * right[1] + v * up[1],
                    origin[2] + u * right[2] + v * up[2]};
      };
      for (const ContactRecord& k : f.contacts) {
        if (k.second == ContactRecord::wall_contact || k.first >= body_of_row.size() ||
            k.second >= body_of_row.size() || body_of_row[k.first] < 0 ||
            body_of_row[k.second] < 0) {
          continue;
        }
        const Vec3 d{k.point[0] - s.position[0], k.point[1] - s.position[1],
                     k.point[2] - s.position[2]};
        if (std::abs(dot(d, s.tangent)) > grain_radius_ ||
            dot(d, d) > 4 * view_half_height_ * view_half_height_) {
          continue;
        }
        const Vec3& x1 = f.position[static_cast<std::size_t>(body_of_row[k.first])];
        const Vec3& x2 = f.position[static_cast<std::size_t>(body_of_row[k.second])];
        a.push_back(project(x1));
        b.push_back(project(x2));
        radius.push_back(static_cast<float>(tube_radius(std::sqrt(dot(k.force, k.force)))));
      }
    }
    if (a.empty()) {
      set_mesh(p.forces, vtkNew<vtkPolyData>());
      return;
    }
    vtkNew<vtkTubeFilter> tubes;
    tubes->SetInputData(segments(a, b, radius));
    tubes->SetVaryRadiusToVaryRadiusByAbsoluteScalar();
    tubes->SetNumberOfSides(8);
    tubes->CappingOn();
    tubes->Update();
    set_mesh(p.forces, tubes->GetOutput());
  }

  const MovieContext c_;
  std::vector<TunnelSample> path_;
  std::vector<Vec3> up_;
  std::size_t frames_;
  double grain_radius_ = 0, max_radius_ = 0, view_half_height_ = 0, slab_ = 0, half_width_ = 0;
  double force_scale_ = 1;
  vtkSmartPointer<vtkLookupTable> palette_, force_colours_;
  std::vector<Panel> panels_;
  vtkTextActor* where_{};
};

}  // namespace

MovieRecipe cross_sections_recipe(const Project& project, const RenderOptions& options) {
  (void)scans_in_range(project, options);
  const Tunnel& t = chosen_tunnel(project, options, "cross-sections");
  std::vector<TunnelSample> path = t.samples;
  // From the end nearest the container top, looking the way the tunnel goes.
  if (path.front().position[2] < path.back().position[2]) {
    std::reverse(path.begin(), path.end());
    for (auto& s : path) {
      s.tangent = {-s.tangent[0], -s.tangent[1], -s.tangent[2]};
    }
  }
  const std::size_t frames = options.duration_s > 0 ? frames_for(options, 0) : path.size();
  return {frames, [&t, path = std::move(path), frames](const MovieContext& c) {
            return std::make_unique<CrossSectionScene>(c, t, path, frames);
          }};
}

}  // namespace burrow::scene::detail
