#include "burrow/scene/project_scene.h"

#include <vtkActor.h>
#include <vtkAppendPolyData.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkFloatArray.h>
#include <vtkFlyingEdges3D.h>
#include <vtkGlyph3D.h>
#include <vtkImageData.h>
#include <vtkLookupTable.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkPolyDataNormals.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkSphereSource.h>
#include <vtkTransform.h>
#include <vtkTransformPolyDataFilter.h>
#include <vtkUnsignedIntArray.h>
#include <cmath>
#include <numbers>

namespace burrow::scene {

vtkSmartPointer<vtkPolyData> avatar_surface(const AvatarSet& avatars, std::size_t a,
                                            std::size_t row) {
  const AvatarView v = avatars.view(a);
  vtkNew<vtkImageData> grid;
  grid->SetDimensions(static_cast<int>(v.grid_dims[0]), static_cast<int>(v.grid_dims[1]),
                      static_cast<int>(v.grid_dims[2]));
  grid->SetSpacing(v.grid_spacing, v.grid_spacing, v.grid_spacing);
  grid->SetOrigin(v.grid_origin[0], v.grid_origin[1], v.grid_origin[2]);
  vtkNew<vtkFloatArray> phi;
  phi->SetName("phi");
  phi->SetNumberOfValues(static_cast<vtkIdType>(v.phi.size()));
  std::copy(v.phi.begin(), v.phi.end(), phi->GetPointer(0));
  grid->GetPointData()->SetScalars(phi);

  vtkNew<vtkFlyingEdges3D> contour;
  contour->SetInputData(grid);
  contour->SetValue(0, 0.0);
  contour->ComputeNormalsOff();
  contour->ComputeScalarsOff();

  // Principal frame → world: rotate by the orientation, then move to the centre of mass.
  const Quat& q = v.orientation;
  const double angle = 2.0 * std::acos(std::clamp(q[0], -1.0, 1.0)) * 180.0 / std::numbers::pi;
  const double s = std::sqrt(std::max(0.0, 1.0 - q[0] * q[0]));
  vtkNew<vtkTransform> transform;
  transform->PostMultiply();
  if (s > 1e-12) {
    transform->RotateWXYZ(angle, q[1] / s, q[2] / s, q[3] / s);
  }
  transform->Translate(v.center_of_mass[0], v.center_of_mass[1], v.center_of_mass[2]);
  vtkNew<vtkTransformPolyDataFilter> placed;
  placed->SetInputConnection(contour->GetOutputPort());
  placed->SetTransform(transform);
  placed->Update();

  vtkSmartPointer<vtkPolyData> surface = placed->GetOutput();
  vtkNew<vtkUnsignedIntArray> rows;
  rows->SetName("grain_row");
  rows->SetNumberOfValues(surface->GetNumberOfPoints());
  rows->Fill(static_cast<double>(row));
  surface->GetPointData()->AddArray(rows);
  surface->GetPointData()->SetActiveScalars("grain_row");
  return surface;
}

vtkSmartPointer<vtkPolyData> container_outline(const Container& c, int segments) {
  vtkNew<vtkPoints> points;
  vtkNew<vtkCellArray> lines;
  const double z0 = c.axis_center[2], z1 = c.axis_center[2] + c.height;
  for (const auto& [z, r] : {std::pair{z0, c.bottom_radius}, std::pair{z1, c.top_radius}}) {
    const vtkIdType first = points->GetNumberOfPoints();
    for (int k = 0; k < segments; ++k) {
      const double t = 2 * std::numbers::pi * k / segments;
      points->InsertNextPoint(c.axis_center[0] + r * std::cos(t),
                              c.axis_center[1] + r * std::sin(t), z);
    }
    lines->InsertNextCell(segments + 1);
    for (int k = 0; k <= segments; ++k) {
      lines->InsertCellPoint(first + k % segments);
    }
  }
  for (int k = 0; k < segments; k += segments / 8) {
    lines->InsertNextCell(2);
    lines->InsertCellPoint(k);
    lines->InsertCellPoint(segments + k);
  }
  vtkNew<vtkPolyData> outline;
  outline->SetPoints(points);
  outline->SetLines(lines);
  return outline;
}

ProjectScene::ProjectScene(vtkRenderer* renderer) : renderer_(renderer) {}

ProjectScene::~ProjectScene() {
  clear();
}

vtkActor* ProjectScene::grains_actor() const {
  return grains_.Get();
}
vtkActor* ProjectScene::container_actor() const {
  return container_.Get();
}

void ProjectScene::clear() {
  if (grains_ != nullptr) {
    renderer_->RemoveActor(grains_);
    grains_ = nullptr;
  }
  if (container_ != nullptr) {
    renderer_->RemoveActor(container_);
    container_ = nullptr;
  }
  grain_count_ = 0;
}

void ProjectScene::show(const Project& project) {
  clear();
  const AvatarSet& avatars = project.avatars;
  if (avatars.size() > 0) {
    vtkNew<vtkAppendPolyData> all;
    for (std::size_t a = 0; a < avatars.size(); ++a) {
      all->AddInputData(avatar_surface(avatars, a, a));
    }
    vtkNew<vtkPolyDataNormals> normals;
    normals->SetInputConnection(all->GetOutputPort());
    normals->SplittingOff();
    normals->Update();

    // A categorical sand palette: neighbours get visibly different tones.
    vtkNew<vtkLookupTable> palette;
    const int tones = 12;
    palette->SetNumberOfTableValues(tones);
    for (int k = 0; k < tones; ++k) {
      const double shade = 0.55 + 0.4 * ((k * 5) % tones) / double(tones - 1);
      palette->SetTableValue(k, 0.93 * shade, 0.80 * shade, 0.55 * shade, 1.0);
    }
    palette->SetIndexedLookup(false);
    palette->SetTableRange(0, tones - 1);
    palette->Build();
    // Map grain rows onto the palette cyclically.
    vtkPolyData* surface = normals->GetOutput();
    auto* rows = vtkUnsignedIntArray::SafeDownCast(surface->GetPointData()->GetArray("grain_row"));
    vtkNew<vtkFloatArray> tone;
    tone->SetName("tone");
    tone->SetNumberOfValues(surface->GetNumberOfPoints());
    for (vtkIdType p = 0; p < surface->GetNumberOfPoints(); ++p) {
      tone->SetValue(p, static_cast<float>(rows->GetValue(p) % tones));
    }
    surface->GetPointData()->SetScalars(tone);

    vtkNew<vtkPolyDataMapper> mapper;
    mapper->SetInputData(surface);
    mapper->SetLookupTable(palette);
    mapper->SetScalarRange(0, tones - 1);
    mapper->SetScalarModeToUsePointData();
    mapper->ScalarVisibilityOn();
    grains_ = vtkSmartPointer<vtkActor>::New();
    grains_->SetMapper(mapper);
    grains_->GetProperty()->SetSpecular(0.2);
    renderer_->AddActor(grains_);
    grain_count_ = avatars.size();
  } else if (project.grains.size() > 0) {
    // Segmented but no avatars yet: each grain as a sphere of its equivalent radius.
    const GrainTable& g = project.grains;
    vtkNew<vtkPoints> centres;
    vtkNew<vtkFloatArray> radii;
    radii->SetName("radius");
    for (std::size_t r = 0; r < g.size(); ++r) {
      centres->InsertNextPoint(g.centroid[r][0], g.centroid[r][1], g.centroid[r][2]);
      radii->InsertNextValue(static_cast<float>(g.equivalent_radius[r]));
    }
    vtkNew<vtkPolyData> points;
    points->SetPoints(centres);
    points->GetPointData()->SetScalars(radii);
    vtkNew<vtkSphereSource> sphere;
    sphere->SetRadius(1.0);
    sphere->SetThetaResolution(16);
    sphere->SetPhiResolution(12);
    vtkNew<vtkGlyph3D> glyphs;
    glyphs->SetSourceConnection(sphere->GetOutputPort());
    glyphs->SetInputData(points);
    glyphs->SetScaleModeToScaleByScalar();
    glyphs->SetScaleFactor(1.0);
    glyphs->SetColorModeToColorByScalar();
    vtkNew<vtkPolyDataMapper> mapper;
    mapper->SetInputConnection(glyphs->GetOutputPort());
    mapper->ScalarVisibilityOff();
    grains_ = vtkSmartPointer<vtkActor>::New();
    grains_->SetMapper(mapper);
    grains_->GetProperty()->SetColor(0.85, 0.74, 0.52);
    grains_->GetProperty()->SetSpecular(0.2);
    renderer_->AddActor(grains_);
    grain_count_ = g.size();
  }
  if (project.container.defined()) {
    vtkNew<vtkPolyDataMapper> mapper;
    mapper->SetInputData(container_outline(project.container));
    container_ = vtkSmartPointer<vtkActor>::New();
    container_->SetMapper(mapper);
    container_->GetProperty()->SetColor(0.55, 0.75, 0.95);
    container_->GetProperty()->SetLineWidth(1.5);
    renderer_->AddActor(container_);
  }
  // z is up in the sample; look at it obliquely from slightly above, as from a bench.
  vtkCamera* camera = renderer_->GetActiveCamera();
  camera->SetFocalPoint(0, 0, 0);
  camera->SetPosition(1.0, -1.6, 0.9);
  camera->SetViewUp(0, 0, 1);
  renderer_->ResetCamera();
}

}  // namespace burrow::scene
