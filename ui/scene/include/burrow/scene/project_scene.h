#pragma once
// Geometry of a project for VTK: a grain's surface from its avatar's level set, and the
// container's outline. (The app's 3D view is ExplorerScene.)

#include <vtkNew.h>
#include <vtkSmartPointer.h>
#include <cstddef>

#include "burrow/model/project.h"

class vtkActor;
class vtkPolyData;
class vtkRenderer;

namespace burrow::scene {

/// Triangulated zero level set of avatar `a`, in world coordinates (m), with a point
/// scalar array "grain_row" holding `row` (for colouring by grain).
[[nodiscard]] vtkSmartPointer<vtkPolyData> avatar_surface(const AvatarSet& avatars, std::size_t a,
                                                          std::size_t row);

/// Outline of the container: rings at the bottom and the top, and generator lines.
[[nodiscard]] vtkSmartPointer<vtkPolyData> container_outline(const Container& container,
                                                             int segments = 96);

}  // namespace burrow::scene
