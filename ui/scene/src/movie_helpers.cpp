#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkFloatArray.h>
#include <vtkLookupTable.h>
#include <vtkMapper.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkTubeFilter.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "burrow/error.h"
#include "burrow/scene/project_scene.h"
#include "movie_scene.h"

namespace burrow::scene::detail {

std::size_t frames_for(const RenderOptions& options, double natural_s) {
  const double seconds = options.duration_s > 0 ? options.duration_s : natural_s;
  return std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(seconds * options.fps)));
}

std::vector<int> scans_in_range(const Project& project, const RenderOptions& options) {
  std::vector<int> scans;
  const auto in_range = [&](int f) {
    return (options.first_frame < 0 || f >= options.first_frame) &&
           (options.last_frame < 0 || f <= options.last_frame);
  };
  if (in_range(0)) {
    scans.push_back(0);
  }
  for (const std::int32_t f : project.excavation.frame_indices) {
    if (f != 0 && in_range(f)) {
      scans.push_back(f);
    }
  }
  if (scans.empty()) {
    throw ParameterError("frames " + std::to_string(options.first_frame) + ":" +
                         std::to_string(options.last_frame) + " select no scan of '" +
                         project.name + "'; expected a range within 0:" +
                         std::to_string(project.excavation.frame_indices.empty()
                                            ? 0
                                            : project.excavation.frame_indices.back()));
  }
  return scans;
}

std::string scan_label(const Project& project, int scan) {
  if (scan == 0) {
    return "reference scan";
  }
  const auto& e = project.excavation;
  for (std::size_t k = 0; k < e.frame_indices.size(); ++k) {
    if (e.frame_indices[k] == scan) {
      std::array<char, 64> text{};
      std::snprintf(text.data(), text.size(), "scan %d · %.0f min", scan, e.frame_times_minutes[k]);
      return text.data();
    }
  }
  return "scan " + std::to_string(scan);
}

std::vector<std::uint8_t> present_at(const Project& project, int scan) {
  const auto& removal = project.excavation.removal_frame;
  std::vector<std::uint8_t> present(project.grains.size(), 1);
  for (std::size_t r = 0; r < removal.size() && r < present.size(); ++r) {
    present[r] = (removal[r] < 0 || removal[r] > scan) ? 1 : 0;
  }
  return present;
}

int next_scan(const Project& project, int scan) {
  for (const std::int32_t f : project.excavation.frame_indices) {
    if (f > scan) {
      return f;
    }
  }
  return -1;
}

const SimulationFrame* simulation_at(const Project& project, int scan) {
  for (const auto& f : project.simulation_frames) {
    if (f.frame_index == scan) {
      return &f;
    }
  }
  return nullptr;
}

const Tunnel& chosen_tunnel(const Project& project, const RenderOptions& options,
                            std::string_view movie) {
  if (project.tunnels.empty()) {
    throw ParameterError("the " + std::string(movie) + " movie needs tunnels and '" + project.name +
                         "' has none; run burrow-cli tunnels first");
  }
  const Tunnel* best = nullptr;
  for (const Tunnel& t : project.tunnels) {
    if (options.tunnel_id >= 0) {
      if (t.id == options.tunnel_id) {
        best = &t;
      }
    } else if (!t.samples.empty() &&
               (best == nullptr || t.samples.back().arc_length > best->samples.back().arc_length)) {
      best = &t;
    }
  }
  if (best == nullptr || best->samples.size() < 2) {
    std::string ids;
    for (const Tunnel& t : project.tunnels) {
      ids += (ids.empty() ? "" : ", ") + std::to_string(t.id);
    }
    throw ParameterError("tunnel " + std::to_string(options.tunnel_id) + " is not in '" +
                         project.name + "' (or has no samples); expected one of " + ids);
  }
  return *best;
}

int font_pixels(const RenderOptions& options, double fraction_of_height) {
  return std::max(10, static_cast<int>(std::lround(options.height * fraction_of_height)));
}

vtkTextActor* add_label(vtkRenderer* renderer, const std::string& text, int corner,
                        int font_pixels) {
  vtkNew<vtkTextActor> label;
  label->SetInput(text.c_str());
  vtkTextProperty* p = label->GetTextProperty();
  p->SetFontSize(font_pixels);
  p->SetColor(0.92, 0.92, 0.92);
  p->SetFontFamilyToArial();
  p->SetJustification(corner % 2 == 0 ? VTK_TEXT_LEFT : VTK_TEXT_RIGHT);
  p->SetVerticalJustification(corner < 2 ? VTK_TEXT_TOP
                                         : (corner < 4 ? VTK_TEXT_BOTTOM : VTK_TEXT_CENTERED));
  label->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  const double x = corner % 2 == 0 ? 0.02 : 0.98;
  const double y = corner < 2 ? 0.97 : (corner < 4 ? 0.03 : 0.5);
  label->GetPositionCoordinate()->SetValue(x, y);
  renderer->AddActor2D(label);
  return label;  // the renderer holds the reference
}

vtkTextActor* add_title(vtkRenderer* renderer, const RenderOptions& options,
                        const std::string& fallback, int corner) {
  return add_label(renderer, options.title.empty() ? fallback : options.title, corner,
                   font_pixels(options, 0.035));
}

vtkSmartPointer<vtkLookupTable> sand_palette() {
  auto palette = vtkSmartPointer<vtkLookupTable>::New();
  const int tones = 12;
  palette->SetNumberOfTableValues(tones);
  for (int k = 0; k < tones; ++k) {
    const double shade = 0.55 + 0.4 * ((k * 5) % tones) / double(tones - 1);
    palette->SetTableValue(k, 0.93 * shade, 0.80 * shade, 0.55 * shade, 1.0);
  }
  palette->SetTableRange(0, tones - 1);
  palette->Build();
  return palette;
}

vtkSmartPointer<vtkLookupTable> sand_palette_with(const Colour& highlight) {
  auto palette = vtkSmartPointer<vtkLookupTable>::New();
  palette->SetNumberOfTableValues(13);
  const auto sand = sand_palette();
  for (int k = 0; k < 12; ++k) {
    std::array<double, 4> rgba{};
    sand->GetTableValue(k, rgba.data());
    palette->SetTableValue(k, rgba.data());
  }
  palette->SetTableValue(12, highlight[0], highlight[1], highlight[2], 1.0);
  palette->SetTableRange(0, 12);
  palette->Build();
  return palette;
}

vtkSmartPointer<vtkActor> plain_actor(const Colour& colour, double line_width) {
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(vtkNew<vtkPolyData>());
  mapper->ScalarVisibilityOff();
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(colour[0], colour[1], colour[2]);
  actor->GetProperty()->SetLineWidth(static_cast<float>(line_width));
  actor->GetProperty()->LightingOff();
  return actor;
}

void add_colour_bar(vtkRenderer* renderer, vtkLookupTable* table, const std::string& title,
                    const char* format, int labels, double x, const RenderOptions& options) {
  vtkNew<vtkScalarBarActor> bar;
  bar->SetLookupTable(table);
  bar->SetTitle(title.c_str());
  bar->SetNumberOfLabels(labels);
  bar->SetLabelFormat(format);
  bar->SetPosition(x, 0.12);
  bar->SetWidth(0.98 - x);
  bar->SetHeight(0.6);
  bar->UnconstrainedFontSizeOn();
  bar->GetTitleTextProperty()->SetFontSize(font_pixels(options, 0.022));
  bar->GetLabelTextProperty()->SetFontSize(font_pixels(options, 0.018));
  renderer->AddActor2D(bar);
}

std::vector<float> sand_values(std::size_t rows) {
  std::vector<float> v(rows);
  for (std::size_t r = 0; r < rows; ++r) {
    v[r] = static_cast<float>(r % 12);
  }
  return v;
}

vtkSmartPointer<vtkActor> mesh_actor(vtkPolyData* mesh, vtkLookupTable* table, double low,
                                     double high) {
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(mesh);
  mapper->SetLookupTable(table);
  mapper->SetScalarRange(low, high);
  mapper->SetScalarModeToUseCellData();
  mapper->ScalarVisibilityOn();
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetSpecular(0.15);
  actor->GetProperty()->SetSpecularPower(20);
  return actor;
}

void set_mesh(vtkActor* actor, vtkPolyData* mesh) {
  vtkPolyDataMapper::SafeDownCast(actor->GetMapper())->SetInputData(mesh);
}

vtkSmartPointer<vtkPolyData> segments(std::span<const Vec3> a, std::span<const Vec3> b,
                                      std::span<const float> values) {
  vtkNew<vtkPoints> points;
  vtkNew<vtkCellArray> lines;
  vtkNew<vtkFloatArray> scalars;
  scalars->SetName("value");
  for (std::size_t k = 0; k < a.size(); ++k) {
    const vtkIdType p0 = points->InsertNextPoint(a[k][0], a[k][1], a[k][2]);
    const vtkIdType p1 = points->InsertNextPoint(b[k][0], b[k][1], b[k][2]);
    scalars->InsertNextValue(values.empty() ? 0.0F : values[k]);
    scalars->InsertNextValue(values.empty() ? 0.0F : values[k]);
    lines->InsertNextCell(2);
    lines->InsertCellPoint(p0);
    lines->InsertCellPoint(p1);
  }
  auto out = vtkSmartPointer<vtkPolyData>::New();
  out->SetPoints(points);
  out->SetLines(lines);
  out->GetPointData()->SetScalars(scalars);
  return out;
}

double median(std::vector<double> values) {
  if (values.empty()) {
    return 0;
  }
  const auto middle = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  return *middle;
}

std::vector<std::int64_t> frame_index_of_rows(const SimulationFrame& frame, std::size_t rows) {
  std::vector<std::int64_t> index(rows, -1);
  for (std::size_t k = 0; k < frame.grain_rows.size(); ++k) {
    if (frame.grain_rows[k] < rows) {
      index[frame.grain_rows[k]] = static_cast<std::int64_t>(k);
    }
  }
  return index;
}

vtkSmartPointer<vtkPolyData> branch_tubes(std::span<const Vec3> a, std::span<const Vec3> b,
                                          std::span<const float> radius) {
  if (a.empty()) {
    return vtkSmartPointer<vtkPolyData>::New();
  }
  vtkNew<vtkTubeFilter> tubes;
  tubes->SetInputData(segments(a, b, radius));
  tubes->SetVaryRadiusToVaryRadiusByAbsoluteScalar();
  tubes->SetNumberOfSides(8);
  tubes->CappingOn();
  tubes->Update();
  return tubes->GetOutput();
}

void orbit_camera(vtkCamera* camera, const std::array<double, 3>& start, double degrees) {
  std::array<double, 3> focal{};
  camera->GetFocalPoint(focal.data());
  const double a = degrees * std::numbers::pi / 180, c = std::cos(a), s = std::sin(a);
  const double dx = start[0] - focal[0], dy = start[1] - focal[1];
  camera->SetPosition(focal[0] + c * dx - s * dy, focal[1] + s * dx + c * dy, start[2]);
  camera->SetViewUp(0, 0, 1);
}

vtkSmartPointer<vtkActor> container_actor(const Project& project) {
  if (!project.container.defined()) {
    return nullptr;
  }
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(container_outline(project.container));
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(0.55, 0.75, 0.95);
  actor->GetProperty()->SetLineWidth(1.5);
  return actor;
}

}  // namespace burrow::scene::detail
