#include "burrow/scene/cross_section_panel.h"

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
#include <numbers>

#include "burrow/scene/colour_map.h"
#include "burrow/tunnel/camera_path.h"
#include "burrow/tunnel/wall_radius.h"
#include "movie_scene.h"

namespace burrow::scene {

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

}  // namespace

SectionPath section_path(const Tunnel& tunnel) {
  SectionPath path;
  path.samples = tunnel.samples;
  if (path.samples.empty()) {
    return path;
  }
  // From the end nearest the container top, looking the way the tunnel goes.
  if (path.samples.front().position[2] < path.samples.back().position[2]) {
    std::reverse(path.samples.begin(), path.samples.end());
    for (auto& s : path.samples) {
      s.tangent = {-s.tangent[0], -s.tangent[1], -s.tangent[2]};
    }
  }
  std::vector<Vec3> positions, tangents;
  for (const auto& s : path.samples) {
    positions.push_back(s.position);
    tangents.push_back(s.tangent);
  }
  path.up = tunnel::parallel_transport_up(positions, tangents, Vec3{0, 0, 1});
  return path;
}

double section_force_scale(const Project& project) {
  double f_max = 0;
  for (const auto& f : project.simulation_frames) {
    std::vector<double> magnitudes;
    magnitudes.reserve(f.contacts.size());
    for (const auto& k : f.contacts) {
      magnitudes.push_back(std::sqrt(dot(k.force, k.force)));
    }
    if (!magnitudes.empty()) {
      std::sort(magnitudes.begin(), magnitudes.end());
      f_max = std::max(f_max, magnitudes[magnitudes.size() * 99 / 100]);
    }
  }
  return f_max > 0 ? f_max : 1;
}

CrossSectionPanel::CrossSectionPanel(const Project& project, const GrainMeshes& meshes,
                                     vtkRenderer* renderer, int scan, const SectionPath& path,
                                     const std::string& colour_map, double force_scale,
                                     int label_font_px)
    : project_(project),
      meshes_(meshes),
      renderer_(renderer),
      scan_(scan),
      dug_space_(project.grains, project.excavation) {
  const GrainTable& g = project.grains;
  grain_radius_ = detail::median(g.equivalent_radius);
  for (std::size_t r = 0; r < g.size(); ++r) {
    max_radius_ = std::max(max_radius_, std::max(g.radius[r], g.equivalent_radius[r]));
  }
  double widest = 0;
  for (const auto& s : path.samples) {
    widest = std::max(widest, s.radius);
  }
  view_half_height_ = std::max(6 * grain_radius_, 2.5 * widest);
  slab_ = 2 * grain_radius_;
  half_width_ = project.parameters.tunnel.cross_section_half_width_mm * 1e-3;
  force_scale_ = force_scale > 0 ? force_scale : 1;
  palette_ = detail::sand_palette_with(detail::removal_yellow);
  force_colours_ = make_colour_map(colour_map, 0, tube_radius(force_scale_));

  next_ = detail::next_scan(project, scan);
  simulation_ = detail::simulation_at(project, scan);
  present_ = detail::present_at(project, scan);
  front_ = vtkSmartPointer<vtkPlane>::New();
  back_ = vtkSmartPointer<vtkPlane>::New();
  grains_ = detail::mesh_actor(vtkNew<vtkPolyData>(), palette_, 0, 12);
  grains_->GetMapper()->AddClippingPlane(front_);
  grains_->GetMapper()->AddClippingPlane(back_);
  // The inside of a grain cut open by the plane: its back faces, darker.
  vtkNew<vtkProperty> inside;
  inside->SetColor(0.35, 0.3, 0.22);
  grains_->SetBackfaceProperty(inside);
  renderer_->AddActor(grains_);
  outline_ = detail::plain_actor({0.95, 0.95, 0.95}, 2.0);
  wall_ = detail::plain_actor({1.0, 0.55, 0.2}, 2.0);
  centroids_ = detail::plain_actor({0.3, 0.85, 1.0}, 1.0);
  centroids_->GetProperty()->SetPointSize(static_cast<float>(std::max(3.0, label_font_px / 4.0)));
  centroids_->GetProperty()->SetRepresentationToPoints();
  renderer_->AddActor(outline_);
  renderer_->AddActor(wall_);
  renderer_->AddActor(centroids_);
  forces_ = detail::plain_actor({1, 1, 1}, 1.0);
  vtkPolyDataMapper::SafeDownCast(forces_->GetMapper())->SetLookupTable(force_colours_);
  forces_->GetMapper()->SetScalarRange(0, tube_radius(force_scale_));
  forces_->GetMapper()->ScalarVisibilityOn();
  renderer_->AddActor(forces_);
  if (label_font_px > 0) {
    std::string label = detail::scan_label(project, scan);
    if (simulation_ == nullptr && !project.simulation_frames.empty()) {
      label += " (not simulated)";
    }
    label_ = detail::add_label(renderer_, label, 2, label_font_px);
  }
  vtkCamera* camera = renderer_->GetActiveCamera();
  camera->ParallelProjectionOn();
  camera->SetParallelScale(view_half_height_);
}

CrossSectionPanel::~CrossSectionPanel() {
  for (auto* actor : {&grains_, &outline_, &wall_, &centroids_, &forces_}) {
    renderer_->RemoveActor(*actor);
  }
  if (label_ != nullptr) {
    renderer_->RemoveActor2D(label_);
  }
}

double CrossSectionPanel::tube_radius(double force) const {
  return 0.25 * grain_radius_ * std::min(1.5, force / force_scale_);
}

void CrossSectionPanel::draw(const TunnelSample& s, const Vec3& up) {
  const Vec3& t = s.tangent;
  const Vec3 right = cross(t, up);
  const double epsilon = 0.05 * grain_radius_;  // overlays just in front of the plane
  const Vec3 overlay_origin = along(s.position, -epsilon, t);

  // Grains whose reference centroid can reach into the visible slab.
  const GrainTable& g = project_.grains;
  const double reach = max_radius_;
  const double half_diagonal = view_half_height_ * std::hypot(1.0, 2.0);
  std::vector<std::uint8_t> select(g.size(), 0);
  std::vector<float> value(g.size(), 0);
  std::vector<Vec3> removed_centroids, standing_centroids;
  next_removed_drawn_ = 0;
  for (std::size_t r = 0; r < g.size(); ++r) {
    const Vec3 d{g.centroid[r][0] - s.position[0], g.centroid[r][1] - s.position[1],
                 g.centroid[r][2] - s.position[2]};
    const double depth = dot(d, t);
    const double lateral = std::sqrt(std::max(0.0, dot(d, d) - depth * depth));
    const bool near = depth > -reach && depth < slab_ + reach && lateral < half_diagonal + reach;
    select[r] = near && present_[r] != 0;
    const std::int32_t gone =
        project_.excavation.removal_frame.empty() ? -1 : project_.excavation.removal_frame[r];
    const bool next = next_ >= 0 && gone == next_;
    value[r] = next ? 12.0F : static_cast<float>(r % 12);
    next_removed_drawn_ += (select[r] != 0 && next) ? 1 : 0;
    if (gone >= 0 && gone <= scan_) {
      removed_centroids.push_back(g.centroid[r]);
    } else {
      standing_centroids.push_back(g.centroid[r]);
    }
  }
  detail::set_mesh(grains_, meshes_.assemble(meshes_.reference(), select, value));
  front_->SetOrigin(s.position.data());
  front_->SetNormal(t.data());
  const Vec3 back_origin = along(s.position, slab_, t);
  back_->SetOrigin(back_origin.data());
  back_->SetNormal(-t[0], -t[1], -t[2]);

  // The section of this tunnel's removed grains so far: projected centroids, hull, radius.
  // By the tunnel analysis's own test (tunnel::DugSpace::in_section): only grains within
  // four half-widths of the centreline point, seen from it through dug space, count, so a
  // neighbouring tunnel crossing the plane or dug beside this one stays out.
  const double reach_of_tunnel = 4 * half_width_;
  std::vector<tunnel::Point2> in_plane;
  for (const Vec3& x : removed_centroids) {
    if (dug_space_.in_section(s.position, t, x, half_width_, reach_of_tunnel)) {
      const Vec3 d{x[0] - s.position[0], x[1] - s.position[1], x[2] - s.position[2]};
      in_plane.push_back({dot(d, right), dot(d, up)});
    }
  }
  // Its wall, as the analysis finds it (tunnels.cpp): the grains still standing at this
  // scan within the same slab and reach. Each counts for the dug space's kept-grain
  // weight — 1 for a whole table; for one that keeps some of the never-removed grains, the
  // grains removed after this scan are counted that many times too.
  std::vector<double> inside, outside;
  for (const auto& q : in_plane) {
    inside.push_back(std::hypot(q[0], q[1]));
  }
  for (const Vec3& x : standing_centroids) {
    const Vec3 d{x[0] - s.position[0], x[1] - s.position[1], x[2] - s.position[2]};
    const double depth = dot(d, t), squared = dot(d, d);
    if (std::abs(depth) <= half_width_ && squared <= reach_of_tunnel * reach_of_tunnel) {
      outside.push_back(std::sqrt(std::max(0.0, squared - depth * depth)));
    }
  }
  wall_radius_ = tunnel::wall_radius(
      inside, outside, project_.parameters.tunnel.wall_margin_mm * 1e-3,
      tunnel::kept_grain_weight(project_.parameters.tunnel.kept_grain_weight, dug_space_));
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
  detail::set_mesh(centroids_, centroid_points);
  centroids_drawn_ = in_plane.size();

  vtkNew<vtkPoints> outline_points;
  const auto hull = tunnel::convex_hull(in_plane);
  section_ = tunnel::planar_section(in_plane);
  if (hull.size() >= 3) {
    lines->InsertNextCell(static_cast<vtkIdType>(hull.size() + 1));
    for (std::size_t k = 0; k <= hull.size(); ++k) {
      const Vec3 w = to_world(hull[k % hull.size()]);
      lines->InsertCellPoint(outline_points->InsertNextPoint(w.data()));
    }
  }
  if (section_.radius > 0) {
    const int segments = 64;
    lines->InsertNextCell(segments + 1);
    for (int k = 0; k <= segments; ++k) {
      const double a = 2 * std::numbers::pi * k / segments;
      const Vec3 w = to_world({section_.centre[0] + section_.radius * std::cos(a),
                               section_.centre[1] + section_.radius * std::sin(a)});
      lines->InsertCellPoint(outline_points->InsertNextPoint(w.data()));
    }
  }
  vtkNew<vtkPolyData> outline;
  outline->SetPoints(outline_points);
  outline->SetLines(lines);
  detail::set_mesh(outline_, outline);
  // The wall: a circle about the sample point, in its own colour.
  vtkNew<vtkPoints> wall_points;
  vtkNew<vtkCellArray> wall_lines;
  if (wall_radius_ > 0) {
    const int segments = 64;
    wall_lines->InsertNextCell(segments + 1);
    for (int k = 0; k <= segments; ++k) {
      const double a = 2 * std::numbers::pi * k / segments;
      const Vec3 w = to_world({wall_radius_ * std::cos(a), wall_radius_ * std::sin(a)});
      wall_lines->InsertCellPoint(wall_points->InsertNextPoint(w.data()));
    }
  }
  vtkNew<vtkPolyData> wall;
  wall->SetPoints(wall_points);
  wall->SetLines(wall_lines);
  detail::set_mesh(wall_, wall);

  draw_forces(s, right, up, overlay_origin);

  vtkCamera* camera = renderer_->GetActiveCamera();
  const Vec3 eye = along(s.position, -0.1, t);
  camera->SetPosition(eye.data());
  camera->SetFocalPoint(s.position.data());
  camera->SetViewUp(up.data());
  camera->SetClippingRange(0.05, 0.1 + slab_ + 2 * reach);
}

// Branch vectors of contacts whose point lies within a grain radius of the plane, projected
// onto it, as tubes whose radius (and colour) grows with the force.
void CrossSectionPanel::draw_forces(const TunnelSample& s, const Vec3& right, const Vec3& up,
                                    const Vec3& origin) {
  std::vector<Vec3> a, b;
  std::vector<float> radius;
  if (simulation_ != nullptr) {
    const SimulationFrame& f = *simulation_;
    const std::vector<std::int64_t> body_of_row =
        detail::frame_index_of_rows(f, project_.grains.size());
    const auto project = [&](const Vec3& x) {
      const Vec3 d{x[0] - s.position[0], x[1] - s.position[1], x[2] - s.position[2]};
      const double u = dot(d, right), v = dot(d, up);
      return Vec3{origin[0] + u * right[0] + v * up[0], origin[1] + u * right[1] + v * up[1],
                  origin[2] + u * right[2] + v * up[2]};
    };
    for (const ContactRecord& k : f.contacts) {
      if (k.second == ContactRecord::wall_contact || k.first >= body_of_row.size() ||
          k.second >= body_of_row.size() || body_of_row[k.first] < 0 || body_of_row[k.second] < 0) {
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
  forces_drawn_ = a.size();
  detail::set_mesh(forces_, detail::branch_tubes(a, b, radius));
  if (a.empty()) {
    return;
  }
}

}  // namespace burrow::scene
