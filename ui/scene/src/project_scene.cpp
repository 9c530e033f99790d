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

}  // namespace burrow::scene
