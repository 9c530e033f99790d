#include "burrow/scene/explorer_scene.h"

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCellPicker.h>
#include <vtkFloatArray.h>
#include <vtkGlyph3D.h>
#include <vtkLookupTable.h>
#include <vtkPlatonicSolidSource.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkSphereSource.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkTubeFilter.h>
#include <vtkUnsignedIntArray.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <iterator>
#include <limits>

#include "burrow/analysis/exposed_grains.h"
#include "burrow/error.h"
#include "burrow/model/porosity_queries.h"
#include "burrow/scene/colour_map.h"
#include "movie_scene.h"

namespace burrow::scene {

namespace {

constexpr float no_value = std::numeric_limits<float>::quiet_NaN();

double distance_squared(const Vec3& a, const Vec3& b) {
  const double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
  return dx * dx + dy * dy + dz * dz;
}

// Display coordinates (VTK's, y up) of a world point.
std::array<double, 3> to_display(vtkRenderer* renderer, const Vec3& x) {
  renderer->SetWorldPoint(x[0], x[1], x[2], 1.0);
  renderer->WorldToDisplay();
  std::array<double, 3> d{};
  renderer->GetDisplayPoint(d.data());
  return d;
}

double magnitude(const Vec3& v) {
  return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

const char* const colouring_names[] = {"grain",         "removal-frame", "volume",
                                       "contact-force", "coordination",  "porosity"};
// VTK's bundled fonts have no Σ.
const char* const colouring_titles[] = {
    "", "removed in scan", "volume (mm³)", "total |F| (N)", "contacts", "porosity"};

}  // namespace

std::string_view colouring_name(GrainColouring colouring) {
  return colouring_names[static_cast<int>(colouring)];
}

GrainColouring parse_colouring(std::string_view name) {
  for (int k = 0; k < static_cast<int>(std::size(colouring_names)); ++k) {
    if (name == colouring_names[k]) {
      return static_cast<GrainColouring>(k);
    }
  }
  throw ParameterError(
      "unknown grain colouring '" + std::string(name) +
      "'; expected grain, removal-frame, volume, contact-force, coordination or porosity");
}

std::vector<int> time_line(const Project& project) {
  std::vector<int> scans{0};
  for (const std::int32_t f : project.excavation.frame_indices) {
    if (f > scans.back()) {
      scans.push_back(f);
    }
  }
  return scans;
}

std::vector<float> grain_values(const Project& project, GrainColouring colouring, int scan) {
  return grain_values(project, colouring, scan, detail::simulation_at(project, scan));
}

std::vector<float> grain_values(const Project& project, GrainColouring colouring, int /*scan*/,
                                const SimulationFrame* frame) {
  const GrainTable& g = project.grains;
  const std::size_t n = g.size();
  std::vector<float> value(n, no_value);
  switch (colouring) {
    case GrainColouring::grain:
      for (std::size_t r = 0; r < n; ++r) {
        value[r] = static_cast<float>(r % 12);
      }
      break;
    case GrainColouring::removal_frame: {
      const auto& removal = project.excavation.removal_frame;
      for (std::size_t r = 0; r < n && r < removal.size(); ++r) {
        if (removal[r] >= 0) {
          value[r] = static_cast<float>(removal[r]);
        }
      }
      break;
    }
    case GrainColouring::volume:
      for (std::size_t r = 0; r < n; ++r) {
        value[r] = static_cast<float>(g.volume[r] * 1e9);
      }
      break;
    case GrainColouring::contact_force:
    case GrainColouring::coordination:
      if (frame != nullptr) {
        const auto body = detail::frame_index_of_rows(*frame, n);
        for (std::size_t r = 0; r < n; ++r) {
          value[r] = body[r] >= 0 ? 0.0F : no_value;
        }
        const bool force = colouring == GrainColouring::contact_force;
        for (const ContactRecord& c : frame->contacts) {
          const float add = force ? static_cast<float>(magnitude(c.force)) : 1.0F;
          if (c.first < n && body[c.first] >= 0) {
            value[c.first] += add;
          }
          if (c.second != ContactRecord::wall_contact && c.second < n && body[c.second] >= 0) {
            value[c.second] += add;
          }
        }
      } else if (colouring == GrainColouring::coordination) {
        for (std::size_t r = 0; r < n; ++r) {
          value[r] = static_cast<float>(g.coordination[r]);
        }
      }
      break;
    case GrainColouring::porosity:
      // NaN (grey) where the scan had no porosity measured or the window is mostly not sand.
      for (std::size_t r = 0; r < n; ++r) {
        value[r] = static_cast<float>(porosity_at(project.porosity, g.centroid[r]));
      }
      break;
  }
  return value;
}

ExplorerScene::ExplorerScene(vtkRenderer* renderer) : renderer_(renderer) {}

ExplorerScene::~ExplorerScene() {
  clear();
}

vtkActor* ExplorerScene::grains_actor() const {
  return grains_.Get();
}
vtkActor* ExplorerScene::container_actor() const {
  return container_.Get();
}

void ExplorerScene::clear() {
  for (auto* actor : {&grains_, &coarse_, &picked_, &ghosts_, &container_, &tubes_, &knots_,
                      &control_polygons_, &chains_}) {
    if (*actor != nullptr) {
      renderer_->RemoveActor(*actor);
      *actor = nullptr;
    }
  }
  if (bar_ != nullptr) {
    renderer_->RemoveActor2D(bar_);
    bar_ = nullptr;
  }
  if (label_ != nullptr) {
    renderer_->RemoveActor2D(label_);
    label_ = nullptr;
  }
  project_ = nullptr;
  meshes_ = nullptr;
  drawn_grains_ = ghosted_grains_ = drawn_chains_ = drawn_triangles_ = 0;
}

void ExplorerScene::show(std::shared_ptr<const Project> project,
                         std::shared_ptr<const GrainMeshes> meshes, bool reset_camera) {
  assert(project != nullptr);
  assert(meshes == nullptr || meshes->grain_count() == project->grains.size());
  clear();
  project_ = std::move(project);
  meshes_ = std::move(meshes);
  grain_radius_ = detail::median(project_->grains.equivalent_radius);
  if (grain_radius_ <= 0) {
    grain_radius_ = 1e-4;
  }

  grains_ = detail::mesh_actor(vtkNew<vtkPolyData>(), detail::sand_palette(), 0, 11);
  coarse_ = detail::mesh_actor(vtkNew<vtkPolyData>(), detail::sand_palette(), 0, 11);
  coarse_->SetVisibility(false);
  picked_ = detail::plain_actor({1.0, 0.2, 0.15}, 2.0);
  picked_->GetProperty()->SetRepresentationToWireframe();
  picked_row_.reset();
  ghosts_ = detail::plain_actor({0.75, 0.72, 0.66});
  ghosts_->GetProperty()->LightingOn();
  ghosts_->GetProperty()->SetOpacity(0.12);
  container_ = detail::container_actor(*project_);
  tubes_ = detail::plain_actor({1, 1, 1});
  tubes_->GetProperty()->LightingOn();
  knots_ = detail::plain_actor({1.0, 0.35, 0.2});
  knots_->GetProperty()->LightingOn();
  control_polygons_ = detail::plain_actor({1.0, 0.6, 0.4}, 1.5);
  chains_ = detail::plain_actor({1, 1, 1});
  chains_->GetProperty()->LightingOn();
  for (auto* actor : {&grains_, &coarse_, &picked_, &ghosts_, &container_, &tubes_, &knots_,
                      &control_polygons_, &chains_}) {
    if (*actor != nullptr) {
      renderer_->AddActor(*actor);
    }
  }
  bar_ = vtkSmartPointer<vtkScalarBarActor>::New();
  bar_->SetPosition(0.9, 0.15);
  bar_->SetWidth(0.08);
  bar_->SetHeight(0.6);
  bar_->SetNumberOfLabels(5);
  bar_->UnconstrainedFontSizeOn();
  bar_->GetTitleTextProperty()->SetFontSize(13);
  bar_->GetLabelTextProperty()->SetFontSize(12);
  renderer_->AddActor2D(bar_);
  label_ = detail::add_label(renderer_, "", 0, 15);

  update(settings_);
  if (reset_camera) {
    vtkCamera* camera = renderer_->GetActiveCamera();
    camera->SetFocalPoint(0, 0, 0);
    camera->SetPosition(1.0, -1.6, 0.9);  // obliquely from slightly above, as from a bench
    camera->SetViewUp(0, 0, 1);
    renderer_->ResetCamera();
  }
}

void ExplorerScene::update(const ExplorerSettings& settings) {
  settings_ = settings;
  if (project_ == nullptr) {
    return;
  }
  const std::vector<int> times = time_line(*project_);
  if (std::find(times.begin(), times.end(), settings_.scan) == times.end()) {
    settings_.scan = 0;
  }
  if (container_ != nullptr) {
    container_->SetVisibility(settings_.show_container);
  }
  draw_grains();
  update_tunnels();
  draw_force_chains();
  std::string text = detail::scan_label(*project_, settings_.scan);
  if (live_ != nullptr) {
    text = "simulating: scan " + std::to_string(live_->frame_index) + " · step " +
           std::to_string(live_->steps) + " · " + std::to_string(live_->grain_rows.size()) +
           " grains";
  } else if (detail::simulation_at(*project_, settings_.scan) != nullptr) {
    text += settings_.simulated_poses ? " · simulated" : " · simulated (reference poses)";
  }
  label_->SetInput(text.c_str());
}

void ExplorerScene::draw_grains() {
  const Project& p = *project_;
  const std::size_t n = p.grains.size();
  drawn_grains_ = ghosted_grains_ = drawn_triangles_ = 0;
  if (meshes_ == nullptr || n == 0 || !settings_.show_grains) {
    detail::set_mesh(grains_, vtkNew<vtkPolyData>());
    detail::set_mesh(coarse_, vtkNew<vtkPolyData>());
    detail::set_mesh(ghosts_, vtkNew<vtkPolyData>());
    bar_->SetVisibility(false);
    culled_grains_ = 0;
    set_interacting(interacting_);
    return;
  }
  const SimulationFrame* frame =
      live_ != nullptr ? live_.get() : detail::simulation_at(p, settings_.scan);
  // A live snapshot shows the scan being simulated, whatever the time bar says.
  const int scan = live_ != nullptr ? live_->frame_index : settings_.scan;
  const std::vector<std::uint8_t> present = detail::present_at(p, scan);
  GrainPoses poses = (frame != nullptr && settings_.simulated_poses) ? meshes_->simulated(*frame)
                                                                     : meshes_->reference();
  // A grain the simulation left out (it fell out of the container) is still drawn where
  // the scan saw it.
  std::vector<std::uint8_t> removed(n, 0);
  for (std::size_t r = 0; r < n; ++r) {
    removed[r] = present[r] == 0 ? 1 : 0;
    if (present[r] != 0 && poses.present[r] == 0) {
      poses.present[r] = 1;
      poses.position[r] = meshes_->reference().position[r];
      poses.orientation[r] = meshes_->reference().orientation[r];
    }
  }

  std::vector<float> value = grain_values(p, settings_.colouring, scan, frame);
  std::vector<std::uint8_t> shown = present;
  vtkSmartPointer<vtkLookupTable> table;
  if (settings_.colouring == GrainColouring::grain) {
    table = detail::sand_palette_with(detail::removal_yellow);
    value_range_ = {0, 0};
    if (settings_.removed == RemovedGrains::highlight) {
      for (std::size_t r = 0; r < n; ++r) {
        if (removed[r] != 0) {
          value[r] = 12;
        }
      }
    }
  } else {
    double low = std::numeric_limits<double>::infinity(), high = -low;
    for (std::size_t r = 0; r < n; ++r) {
      if (!std::isnan(value[r]) &&
          (present[r] != 0 || settings_.colouring == GrainColouring::removal_frame)) {
        low = std::min<double>(low, value[r]);
        high = std::max<double>(high, value[r]);
      }
    }
    if (!(low <= high)) {
      low = 0;
      high = 1;
    } else if (high <= low) {
      high = low + 1;
    }
    value_range_ = {low, high};
    table = make_colour_map(settings_.colour_map, low, high);
    table->SetNanColor(0.55, 0.55, 0.55, 1.0);
  }
  if (settings_.removed == RemovedGrains::highlight) {
    // Removed grains at the scan's reference poses, drawn opaque: in yellow with the sand
    // tones, in their colour-map value otherwise.
    for (std::size_t r = 0; r < n; ++r) {
      if (removed[r] != 0) {
        shown[r] = 1;
        poses.present[r] = 1;
        poses.position[r] = meshes_->reference().position[r];
        poses.orientation[r] = meshes_->reference().orientation[r];
      }
    }
  }
  culled_grains_ = 0;
  if (settings_.cull_hidden && settings_.grain_opacity >= 0.99) {
    std::vector<std::uint8_t> solid(n, 0);
    for (std::size_t r = 0; r < n; ++r) {
      solid[r] = (shown[r] != 0 && poses.present[r] != 0) ? 1 : 0;
    }
    const auto exposed = analysis::exposed_grains(poses.position, solid, 2 * grain_radius_);
    for (std::size_t r = 0; r < n; ++r) {
      if (solid[r] != 0 && exposed[r] == 0) {
        shown[r] = 0;
        ++culled_grains_;
      }
    }
  }
  poses_ = poses;
  vtkSmartPointer<vtkPolyData> mesh = meshes_->assemble(poses, shown, value);
  detail::set_mesh(grains_, mesh);
  auto* mapper = vtkPolyDataMapper::SafeDownCast(grains_->GetMapper());
  mapper->SetLookupTable(table);
  mapper->SetScalarRange(settings_.colouring == GrainColouring::grain ? 0 : value_range_.first,
                         settings_.colouring == GrainColouring::grain ? 12 : value_range_.second);
  grains_->GetProperty()->SetOpacity(std::clamp(settings_.grain_opacity, 0.05, 1.0));
  drawn_triangles_ = static_cast<std::size_t>(mesh->GetNumberOfCells());
  for (std::size_t r = 0; r < n; ++r) {
    drawn_grains_ += shown[r] != 0 ? 1 : 0;
  }
  // The coarse stand-in for camera moves: one icosahedron per drawn grain.
  if (drawn_triangles_ > lod_triangles) {
    vtkNew<vtkPoints> centres;
    vtkNew<vtkFloatArray> radius, colour;
    radius->SetName("radius");
    colour->SetName("value");
    for (std::size_t r = 0; r < n; ++r) {
      if (shown[r] != 0 && poses.present[r] != 0) {
        centres->InsertNextPoint(poses.position[r].data());
        radius->InsertNextValue(static_cast<float>(p.grains.equivalent_radius[r]));
        colour->InsertNextValue(value[r]);
      }
    }
    vtkNew<vtkPolyData> points;
    points->SetPoints(centres);
    points->GetPointData()->AddArray(radius);
    points->GetPointData()->AddArray(colour);
    vtkNew<vtkPlatonicSolidSource> icosahedron;
    icosahedron->SetSolidTypeToIcosahedron();  // circumradius 1
    vtkNew<vtkGlyph3D> glyphs;
    glyphs->SetSourceConnection(icosahedron->GetOutputPort());
    glyphs->SetInputData(points);
    glyphs->SetScaleModeToScaleByScalar();
    glyphs->SetColorModeToColorByScalar();
    glyphs->SetInputArrayToProcess(0, 0, 0, vtkDataObject::FIELD_ASSOCIATION_POINTS, "radius");
    glyphs->SetInputArrayToProcess(3, 0, 0, vtkDataObject::FIELD_ASSOCIATION_POINTS, "value");
    glyphs->Update();
    detail::set_mesh(coarse_, glyphs->GetOutput());
    auto* coarse_mapper = vtkPolyDataMapper::SafeDownCast(coarse_->GetMapper());
    coarse_mapper->SetLookupTable(table);
    coarse_mapper->SetScalarRange(mapper->GetScalarRange());
    coarse_mapper->SetScalarModeToUsePointData();  // the glyphs' active scalars: "value"
  } else {
    detail::set_mesh(coarse_, vtkNew<vtkPolyData>());
  }
  set_interacting(interacting_);
  set_picked(picked_row_);

  if (settings_.removed == RemovedGrains::ghost) {
    vtkSmartPointer<vtkPolyData> ghosts = meshes_->assemble(meshes_->reference(), removed, {});
    detail::set_mesh(ghosts_, ghosts);
    for (std::size_t r = 0; r < n; ++r) {
      ghosted_grains_ += removed[r];
    }
  } else {
    detail::set_mesh(ghosts_, vtkNew<vtkPolyData>());
  }

  const bool has_bar = settings_.colouring != GrainColouring::grain;
  bar_->SetVisibility(has_bar);
  if (has_bar) {
    bar_->SetLookupTable(table);
    bar_->SetTitle(colouring_titles[static_cast<int>(settings_.colouring)]);
    bar_->SetLabelFormat(settings_.colouring == GrainColouring::contact_force ? "%.2g" : "%.3g");
  }
}

void ExplorerScene::update_tunnels() {
  if (project_ == nullptr) {
    return;
  }
  const auto& tunnels = project_->tunnels;
  const bool on = settings_.show_tunnels;
  vtkNew<vtkPoints> line_points;
  vtkNew<vtkCellArray> lines;
  vtkNew<vtkFloatArray> highlighted;
  highlighted->SetName("selected");
  vtkNew<vtkPoints> knot_points, polygon_points;
  vtkNew<vtkCellArray> polygons;
  for (const Tunnel& t : tunnels) {
    if (!on || t.samples.size() < 2) {
      continue;
    }
    const bool selected = t.id == settings_.selected_tunnel;
    lines->InsertNextCell(static_cast<vtkIdType>(t.samples.size()));
    for (const TunnelSample& s : t.samples) {
      lines->InsertCellPoint(line_points->InsertNextPoint(s.position.data()));
      highlighted->InsertNextValue(selected ? 1.0F : 0.0F);
    }
    if (selected || settings_.selected_tunnel < 0) {
      polygons->InsertNextCell(static_cast<vtkIdType>(t.knots.size()));
      for (const Vec3& k : t.knots) {
        knot_points->InsertNextPoint(k.data());
        polygons->InsertCellPoint(polygon_points->InsertNextPoint(k.data()));
      }
    }
  }
  if (lines->GetNumberOfCells() > 0) {
    vtkNew<vtkPolyData> centrelines;
    centrelines->SetPoints(line_points);
    centrelines->SetLines(lines);
    centrelines->GetPointData()->SetScalars(highlighted);
    vtkNew<vtkTubeFilter> tube;
    tube->SetInputData(centrelines);
    tube->SetRadius(0.35 * grain_radius_);
    tube->SetNumberOfSides(12);
    tube->Update();
    detail::set_mesh(tubes_, tube->GetOutput());
    vtkNew<vtkLookupTable> two;
    two->SetNumberOfTableValues(2);
    two->SetTableValue(0, 0.35, 0.75, 1.0, 1.0);
    two->SetTableValue(1, 1.0, 0.55, 0.15, 1.0);
    two->SetTableRange(0, 1);
    two->Build();
    auto* mapper = vtkPolyDataMapper::SafeDownCast(tubes_->GetMapper());
    mapper->SetLookupTable(two);
    mapper->SetScalarRange(0, 1);
    mapper->SetScalarModeToUsePointData();
    mapper->ScalarVisibilityOn();
  } else {
    detail::set_mesh(tubes_, vtkNew<vtkPolyData>());
  }
  vtkNew<vtkPolyData> handles;
  handles->SetPoints(knot_points);
  vtkNew<vtkSphereSource> ball;
  ball->SetRadius(0.6 * grain_radius_);
  ball->SetThetaResolution(14);
  ball->SetPhiResolution(10);
  vtkNew<vtkGlyph3D> glyphs;
  glyphs->SetSourceConnection(ball->GetOutputPort());
  glyphs->SetInputData(handles);
  glyphs->ScalingOff();
  glyphs->Update();
  detail::set_mesh(knots_, glyphs->GetOutput());
  vtkNew<vtkPolyData> polygon;
  polygon->SetPoints(polygon_points);
  polygon->SetLines(polygons);
  detail::set_mesh(control_polygons_, polygon);
}

void ExplorerScene::draw_force_chains() {
  drawn_chains_ = 0;
  const Project& p = *project_;
  const SimulationFrame* frame =
      live_ != nullptr ? live_.get() : detail::simulation_at(p, settings_.scan);
  if (!settings_.show_force_chains || frame == nullptr || frame->contacts.empty()) {
    detail::set_mesh(chains_, vtkNew<vtkPolyData>());
    return;
  }
  const std::size_t n = p.grains.size();
  const auto body = detail::frame_index_of_rows(*frame, n);
  std::vector<double> magnitudes;
  magnitudes.reserve(frame->contacts.size());
  for (const ContactRecord& c : frame->contacts) {
    magnitudes.push_back(magnitude(c.force));
  }
  std::vector<double> sorted = magnitudes;
  std::sort(sorted.begin(), sorted.end());
  const double scale = std::max(sorted[sorted.size() * 99 / 100], 1e-30);
  const double threshold = std::clamp(settings_.force_threshold, 0.0, 1.0) * scale;
  const double region = settings_.force_region_mm * 1e-3;
  const double slab_low = settings_.force_slab_min_mm * 1e-3;
  const double slab_high = settings_.force_slab_max_mm * 1e-3;
  const bool slab = std::isfinite(slab_low) && std::isfinite(slab_high) && slab_high > slab_low;
  std::vector<Vec3> near_points;
  if (region > 0) {
    for (const Tunnel& t : p.tunnels) {
      for (const TunnelSample& s : t.samples) {
        near_points.push_back(s.position);
      }
    }
  }
  std::vector<Vec3> a, b;
  std::vector<float> radius;
  for (std::size_t k = 0; k < frame->contacts.size(); ++k) {
    const ContactRecord& c = frame->contacts[k];
    if (c.second == ContactRecord::wall_contact || c.first >= n || c.second >= n ||
        body[c.first] < 0 || body[c.second] < 0 || magnitudes[k] < threshold) {
      continue;
    }
    if (slab && (c.point[2] < slab_low || c.point[2] > slab_high)) {
      continue;
    }
    if (region > 0) {
      const bool near = std::any_of(near_points.begin(), near_points.end(), [&](const Vec3& x) {
        return distance_squared(x, c.point) <= region * region;
      });
      if (!near) {
        continue;
      }
    }
    a.push_back(frame->position[static_cast<std::size_t>(body[c.first])]);
    b.push_back(frame->position[static_cast<std::size_t>(body[c.second])]);
    radius.push_back(
        static_cast<float>(0.3 * grain_radius_ * std::min(1.5, magnitudes[k] / scale)));
  }
  drawn_chains_ = a.size();
  detail::set_mesh(chains_, detail::branch_tubes(a, b, radius));
  if (a.empty()) {
    return;
  }
  auto* mapper = vtkPolyDataMapper::SafeDownCast(chains_->GetMapper());
  mapper->SetLookupTable(make_colour_map("inferno", 0, 0.45 * grain_radius_));
  mapper->SetScalarRange(0, 0.45 * grain_radius_);
  mapper->ScalarVisibilityOn();
}

void ExplorerScene::set_picked(std::optional<std::size_t> row) {
  picked_row_ = row;
  if (picked_ == nullptr) {
    return;
  }
  if (!row || meshes_ == nullptr || *row >= poses_.present.size() || poses_.present[*row] == 0) {
    detail::set_mesh(picked_, vtkNew<vtkPolyData>());
    return;
  }
  std::vector<std::uint8_t> one(poses_.present.size(), 0);
  one[*row] = 1;
  detail::set_mesh(picked_, meshes_->assemble(poses_, one, {}));
}

void ExplorerScene::set_interacting(bool interacting) {
  interacting_ = interacting;
  if (grains_ == nullptr) {
    return;
  }
  const bool coarse = interacting_ && drawn_triangles_ > lod_triangles && settings_.show_grains;
  coarse_->SetVisibility(coarse);
  grains_->SetVisibility(!coarse);
}

bool ExplorerScene::showing_coarse() const {
  return coarse_ != nullptr && coarse_->GetVisibility() != 0;
}

void ExplorerScene::set_live_frame(std::shared_ptr<const SimulationFrame> frame) {
  live_ = std::move(frame);
  update(settings_);
}

Vec3 ExplorerScene::point_at_depth_of(const Vec3& anchor, int x, int y) const {
  const auto d = to_display(renderer_, anchor);
  renderer_->SetDisplayPoint(x, y, d[2]);
  renderer_->DisplayToWorld();
  double w[4];
  renderer_->GetWorldPoint(w);
  if (w[3] == 0) {
    return anchor;
  }
  return {w[0] / w[3], w[1] / w[3], w[2] / w[3]};
}

std::optional<std::size_t> ExplorerScene::grain_at(int x, int y) const {
  if (grains_ == nullptr || grains_->GetMapper()->GetInput() == nullptr) {
    return std::nullopt;
  }
  vtkNew<vtkCellPicker> picker;
  picker->SetTolerance(0.0005);
  picker->PickFromListOn();
  picker->AddPickList(grains_);
  if (picker->Pick(x, y, 0, renderer_) == 0 || picker->GetCellId() < 0) {
    return std::nullopt;
  }
  auto* mesh = vtkPolyData::SafeDownCast(grains_->GetMapper()->GetInput());
  auto* rows = vtkUnsignedIntArray::SafeDownCast(mesh->GetCellData()->GetArray("grain_row"));
  if (rows == nullptr || picker->GetCellId() >= rows->GetNumberOfValues()) {
    return std::nullopt;
  }
  return rows->GetValue(picker->GetCellId());
}

std::optional<KnotHandle> ExplorerScene::knot_at(int x, int y, double tolerance_px) const {
  if (project_ == nullptr || !settings_.show_tunnels) {
    return std::nullopt;
  }
  std::optional<KnotHandle> best;
  double best_d2 = tolerance_px * tolerance_px;
  for (std::size_t t = 0; t < project_->tunnels.size(); ++t) {
    const Tunnel& tunnel = project_->tunnels[t];
    if (settings_.selected_tunnel >= 0 && tunnel.id != settings_.selected_tunnel) {
      continue;
    }
    for (std::size_t k = 0; k < tunnel.knots.size(); ++k) {
      const auto d = to_display(renderer_, tunnel.knots[k]);
      const double d2 = (d[0] - x) * (d[0] - x) + (d[1] - y) * (d[1] - y);
      if (d2 <= best_d2) {
        best_d2 = d2;
        best = KnotHandle{t, k};
      }
    }
  }
  return best;
}

std::optional<std::pair<std::size_t, Vec3>> ExplorerScene::tunnel_point_at(
    int x, int y, double tolerance_px) const {
  if (project_ == nullptr || !settings_.show_tunnels) {
    return std::nullopt;
  }
  std::optional<std::pair<std::size_t, Vec3>> best;
  double best_d2 = tolerance_px * tolerance_px;
  for (std::size_t t = 0; t < project_->tunnels.size(); ++t) {
    const Tunnel& tunnel = project_->tunnels[t];
    if (settings_.selected_tunnel >= 0 && tunnel.id != settings_.selected_tunnel) {
      continue;
    }
    for (const TunnelSample& s : tunnel.samples) {
      const auto d = to_display(renderer_, s.position);
      const double d2 = (d[0] - x) * (d[0] - x) + (d[1] - y) * (d[1] - y);
      if (d2 <= best_d2) {
        best_d2 = d2;
        best = std::pair{t, s.position};
      }
    }
  }
  return best;
}

}  // namespace burrow::scene
