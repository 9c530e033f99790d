#pragma once
// One slice view of a scan: an axis-aligned slice (axial, coronal or sagittal) of a
// volume in grey with window/level, an optional label overlay (avatar::label_slice,
// coloured by grain or by a per-grain value), and a cursor crosshair that links the three
// views. No Qt.

#include <vtkSmartPointer.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "burrow/model/volume.h"

class vtkActor;
class vtkImageActor;
class vtkImageData;
class vtkImageSlice;
class vtkImageSliceMapper;
class vtkRenderer;
class vtkTextActor;

namespace burrow::scene {

enum class SliceAxis : int { sagittal = 0, coronal = 1, axial = 2 };

class SliceScene {
 public:
  explicit SliceScene(vtkRenderer* renderer);
  ~SliceScene();
  SliceScene(const SliceScene&) = delete;
  SliceScene& operator=(const SliceScene&) = delete;

  /// Shows `volume` (its voxels must be in memory; they are not copied, so it must live
  /// while shown) across `axis`, at the middle slice, window/level over its value range.
  void show(std::shared_ptr<const Volume> volume, SliceAxis axis);
  void clear();
  [[nodiscard]] bool empty() const { return volume_ == nullptr; }

  void set_slice(std::int64_t index);
  [[nodiscard]] std::int64_t slice() const { return index_; }
  [[nodiscard]] std::int64_t slice_count() const;
  [[nodiscard]] SliceAxis axis() const { return axis_; }

  void set_window_level(double window, double level);
  [[nodiscard]] double window() const { return window_; }
  [[nodiscard]] double level() const { return level_; }
  /// The volume's smallest and largest value.
  [[nodiscard]] std::pair<double, double> value_range() const { return range_; }

  /// Overlays the slice's labels (avatar::label_slice of the current slice: 1 + row, 0
  /// none) at `opacity`: each grain in a categorical colour, or, with `row_values` (one
  /// per GrainTable row, NaN for none), by `colour_map` over [low, high]. Empty labels
  /// remove the overlay.
  void set_labels(std::span<const std::uint32_t> labels, double opacity,
                  std::span<const float> row_values = {}, const std::string& colour_map = "viridis",
                  double low = 0, double high = 1);
  /// The crosshair at `point` (m, the volume's frame), drawn in the slice plane; nullopt
  /// hides it.
  void set_cursor(std::optional<Vec3> point);
  /// The point (m, the volume's frame) of the slice under display pixel (x, y), if inside
  /// the volume.
  [[nodiscard]] std::optional<Vec3> point_at(int x, int y) const;
  /// The slice index of `point` across this view's axis.
  [[nodiscard]] std::int64_t slice_of(const Vec3& point) const;
  void reset_camera();

 private:
  void place_overlay();

  vtkRenderer* renderer_;
  std::shared_ptr<const Volume> volume_;
  SliceAxis axis_ = SliceAxis::axial;
  std::int64_t index_ = 0;
  double window_ = 1, level_ = 0.5;
  std::pair<double, double> range_{0, 1};
  vtkSmartPointer<vtkImageData> image_, overlay_image_;
  vtkSmartPointer<vtkImageSliceMapper> mapper_;
  vtkSmartPointer<vtkImageSlice> slice_;
  vtkSmartPointer<vtkImageActor> overlay_;
  vtkSmartPointer<vtkActor> cursor_;
  vtkSmartPointer<vtkTextActor> label_;
  std::optional<Vec3> cursor_point_;
};

}  // namespace burrow::scene
