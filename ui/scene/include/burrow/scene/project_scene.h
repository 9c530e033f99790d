#pragma once
// The 3D scene of a project: grain surfaces from the avatars' level sets and the
// container, as VTK actors added to a renderer. No Qt: the same scene serves the desktop
// app's view and off-screen rendering from the CLI.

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

class ProjectScene {
 public:
  explicit ProjectScene(vtkRenderer* renderer);
  ~ProjectScene();
  ProjectScene(const ProjectScene&) = delete;
  ProjectScene& operator=(const ProjectScene&) = delete;

  /// Replaces what is shown with `project`'s grains and container. Grains are drawn from
  /// their avatars' level sets; a project segmented without avatars shows each grain as
  /// a sphere of its equivalent radius at its centroid.
  void show(const Project& project);
  void clear();

  [[nodiscard]] std::size_t grain_count() const { return grain_count_; }
  [[nodiscard]] vtkActor* grains_actor() const;
  [[nodiscard]] vtkActor* container_actor() const;

 private:
  vtkRenderer* renderer_;
  vtkSmartPointer<vtkActor> grains_;
  vtkSmartPointer<vtkActor> container_;
  std::size_t grain_count_{0};
};

}  // namespace burrow::scene
