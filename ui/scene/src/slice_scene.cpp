#include "burrow/scene/slice_scene.h"

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkFloatArray.h>
#include <vtkImageActor.h>
#include <vtkImageData.h>
#include <vtkImageProperty.h>
#include <vtkImageSlice.h>
#include <vtkImageSliceMapper.h>
#include <vtkLookupTable.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkTextActor.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnsignedIntArray.h>
#include <vtkUnsignedShortArray.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>

#include "burrow/scene/colour_map.h"
#include "movie_scene.h"

namespace burrow::scene {

namespace {

// u and v: the two axes in the slice, in increasing order.
std::pair<std::size_t, std::size_t> in_plane_axes(SliceAxis axis) {
  const int a = static_cast<int>(axis);
  return {a == 0 ? 1u : 0u, a == 2 ? 1u : 2u};
}

const char* axis_name(SliceAxis axis) {
  switch (axis) {
    case SliceAxis::sagittal:
      return "sagittal (x)";
    case SliceAxis::coronal:
      return "coronal (y)";
    case SliceAxis::axial:
      return "axial (z)";
  }
  return "";
}

// A categorical colour per grain row, as in the label views of segmentation tools.
std::array<std::uint8_t, 3> grain_colour(std::uint32_t row) {
  std::uint32_t h = row * 2654435761u;
  h ^= h >> 15;
  return {static_cast<std::uint8_t>(64 + (h & 0xBF)),
          static_cast<std::uint8_t>(64 + ((h >> 8) & 0xBF)),
          static_cast<std::uint8_t>(64 + ((h >> 16) & 0xBF))};
}

}  // namespace

SliceScene::SliceScene(vtkRenderer* renderer) : renderer_(renderer) {}

SliceScene::~SliceScene() {
  clear();
}

void SliceScene::clear() {
  if (slice_ != nullptr) {
    renderer_->RemoveViewProp(slice_);
  }
  if (overlay_ != nullptr) {
    renderer_->RemoveViewProp(overlay_);
  }
  if (cursor_ != nullptr) {
    renderer_->RemoveActor(cursor_);
  }
  if (label_ != nullptr) {
    renderer_->RemoveActor2D(label_);
  }
  slice_ = nullptr;
  overlay_ = nullptr;
  cursor_ = nullptr;
  label_ = nullptr;
  mapper_ = nullptr;
  image_ = nullptr;
  overlay_image_ = nullptr;
  volume_ = nullptr;
}

void SliceScene::show(std::shared_ptr<const Volume> volume, SliceAxis axis) {
  assert(volume != nullptr && volume->in_memory());
  clear();
  volume_ = std::move(volume);
  axis_ = axis;
  const Volume& v = *volume_;
  image_ = vtkSmartPointer<vtkImageData>::New();
  image_->SetDimensions(static_cast<int>(v.dims[0]), static_cast<int>(v.dims[1]),
                        static_cast<int>(v.dims[2]));
  image_->SetSpacing(v.spacing.data());
  image_->SetOrigin(v.origin.data());
  // The voxels are wrapped, not copied (save = 1: VTK never frees them).
  const auto count = static_cast<vtkIdType>(v.voxel_count());
  auto* bytes = const_cast<std::byte*>(v.voxels.data());
  vtkSmartPointer<vtkDataArray> scalars;
  switch (v.type) {
    case VoxelType::uint8: {
      auto a = vtkSmartPointer<vtkUnsignedCharArray>::New();
      a->SetArray(reinterpret_cast<unsigned char*>(bytes), count, 1);
      scalars = a;
      break;
    }
    case VoxelType::uint16: {
      auto a = vtkSmartPointer<vtkUnsignedShortArray>::New();
      a->SetArray(reinterpret_cast<unsigned short*>(bytes), count, 1);
      scalars = a;
      break;
    }
    case VoxelType::float32: {
      auto a = vtkSmartPointer<vtkFloatArray>::New();
      a->SetArray(reinterpret_cast<float*>(bytes), count, 1);
      scalars = a;
      break;
    }
    case VoxelType::uint32: {
      auto a = vtkSmartPointer<vtkUnsignedIntArray>::New();
      a->SetArray(reinterpret_cast<unsigned int*>(bytes), count, 1);
      scalars = a;
      break;
    }
  }
  scalars->SetName("voxels");
  image_->GetPointData()->SetScalars(scalars);
  double r[2];
  scalars->GetRange(r);
  range_ = {r[0], r[1] > r[0] ? r[1] : r[0] + 1};

  mapper_ = vtkSmartPointer<vtkImageSliceMapper>::New();
  mapper_->SetInputData(image_);
  mapper_->SetOrientation(static_cast<int>(axis));
  slice_ = vtkSmartPointer<vtkImageSlice>::New();
  slice_->SetMapper(mapper_);
  slice_->GetProperty()->SetInterpolationTypeToNearest();
  renderer_->AddViewProp(slice_);
  overlay_ = vtkSmartPointer<vtkImageActor>::New();
  overlay_->GetProperty()->SetInterpolationTypeToNearest();
  overlay_->GetProperty()->SetColorWindow(255);
  overlay_->GetProperty()->SetColorLevel(127.5);
  overlay_->SetVisibility(false);
  renderer_->AddViewProp(overlay_);
  cursor_ = detail::plain_actor({1.0, 0.85, 0.2}, 1.0);
  renderer_->AddActor(cursor_);
  label_ = vtkSmartPointer<vtkTextActor>(detail::add_label(renderer_, "", 0, 13));

  set_window_level(range_.second - range_.first, 0.5 * (range_.first + range_.second));
  set_slice(slice_count() / 2);
  reset_camera();
}

std::int64_t SliceScene::slice_count() const {
  return volume_ == nullptr ? 0 : volume_->dims[static_cast<std::size_t>(axis_)];
}

void SliceScene::set_slice(std::int64_t index) {
  if (volume_ == nullptr) {
    return;
  }
  index_ = std::clamp<std::int64_t>(index, 0, slice_count() - 1);
  mapper_->SetSliceNumber(static_cast<int>(index_));
  overlay_->SetVisibility(false);  // the labels belong to a slice: the caller gives new ones
  const auto a = static_cast<std::size_t>(axis_);
  std::array<char, 96> text{};
  std::snprintf(text.data(), text.size(), "%s  %lld / %lld  (%.2f mm)", axis_name(axis_),
                static_cast<long long>(index_), static_cast<long long>(slice_count() - 1),
                (volume_->origin[a] + index_ * volume_->spacing[a]) * 1e3);
  label_->SetInput(text.data());
  set_cursor(cursor_point_);
}

void SliceScene::set_window_level(double window, double level) {
  window_ = std::max(window, 1e-12);
  level_ = level;
  if (slice_ != nullptr) {
    slice_->GetProperty()->SetColorWindow(window_);
    slice_->GetProperty()->SetColorLevel(level_);
  }
}

void SliceScene::set_labels(std::span<const std::uint32_t> labels, double opacity,
                            std::span<const float> row_values, const std::string& colour_map,
                            double low, double high) {
  if (volume_ == nullptr || labels.empty()) {
    if (overlay_ != nullptr) {
      overlay_->SetVisibility(false);
    }
    return;
  }
  const auto [ua, va] = in_plane_axes(axis_);
  const std::int64_t w = volume_->dims[ua], h = volume_->dims[va];
  assert(labels.size() == static_cast<std::size_t>(w * h));
  vtkSmartPointer<vtkLookupTable> table;
  if (!row_values.empty()) {
    table = make_colour_map(colour_map, low, high);
  }
  overlay_image_ = vtkSmartPointer<vtkImageData>::New();
  std::array<int, 3> dims{1, 1, 1};
  dims[ua] = static_cast<int>(w);
  dims[va] = static_cast<int>(h);
  overlay_image_->SetDimensions(dims.data());
  overlay_image_->SetSpacing(volume_->spacing.data());
  Vec3 origin = volume_->origin;
  const auto a = static_cast<std::size_t>(axis_);
  // A quarter voxel towards the camera, so it is not coplanar with the slice.
  origin[a] += (static_cast<double>(index_) + (a == 1 ? -0.25 : 0.25)) * volume_->spacing[a];
  overlay_image_->SetOrigin(origin.data());
  vtkNew<vtkUnsignedCharArray> rgba;
  rgba->SetNumberOfComponents(4);
  rgba->SetNumberOfTuples(static_cast<vtkIdType>(labels.size()));
  const auto alpha = static_cast<std::uint8_t>(std::clamp(opacity, 0.0, 1.0) * 255 + 0.5);
  for (std::size_t p = 0; p < labels.size(); ++p) {
    std::array<std::uint8_t, 4> c{0, 0, 0, 0};
    if (labels[p] != 0) {
      const std::uint32_t row = labels[p] - 1;
      if (table != nullptr) {
        const float value = row < row_values.size() ? row_values[row] : std::nanf("");
        if (!std::isnan(value)) {
          double rgb[3];
          table->GetColor(value, rgb);
          c = {static_cast<std::uint8_t>(rgb[0] * 255), static_cast<std::uint8_t>(rgb[1] * 255),
               static_cast<std::uint8_t>(rgb[2] * 255), alpha};
        }
      } else {
        const auto g = grain_colour(row);
        c = {g[0], g[1], g[2], alpha};
      }
    }
    rgba->SetTypedTuple(static_cast<vtkIdType>(p), c.data());
  }
  overlay_image_->GetPointData()->SetScalars(rgba);
  overlay_->SetInputData(overlay_image_);
  // The flat axis must be named: without a display extent the actor shows a z slice.
  overlay_->SetDisplayExtent(0, dims[0] - 1, 0, dims[1] - 1, 0, dims[2] - 1);
  overlay_->SetVisibility(true);
}

void SliceScene::set_cursor(std::optional<Vec3> point) {
  cursor_point_ = point;
  if (cursor_ == nullptr) {
    return;
  }
  if (!point || volume_ == nullptr) {
    detail::set_mesh(cursor_, vtkNew<vtkPolyData>());
    return;
  }
  const auto [ua, va] = in_plane_axes(axis_);
  const auto a = static_cast<std::size_t>(axis_);
  const Volume& v = *volume_;
  Vec3 c = *point;
  // Just in front of the slice, towards the camera.
  c[a] = v.origin[a] + static_cast<double>(index_) * v.spacing[a] +
         (a == 1 ? -1 : 1) * 0.5 * v.spacing[a];
  vtkNew<vtkPoints> points;
  vtkNew<vtkCellArray> lines;
  for (const std::size_t along : {ua, va}) {
    Vec3 p0 = c, p1 = c;
    p0[along] = v.origin[along] - 0.5 * v.spacing[along];
    p1[along] = v.origin[along] + (static_cast<double>(v.dims[along]) - 0.5) * v.spacing[along];
    lines->InsertNextCell(2);
    lines->InsertCellPoint(points->InsertNextPoint(p0.data()));
    lines->InsertCellPoint(points->InsertNextPoint(p1.data()));
  }
  vtkNew<vtkPolyData> cross;
  cross->SetPoints(points);
  cross->SetLines(lines);
  detail::set_mesh(cursor_, cross);
}

std::optional<Vec3> SliceScene::point_at(int x, int y) const {
  if (volume_ == nullptr) {
    return std::nullopt;
  }
  renderer_->SetDisplayPoint(x, y, 0);
  renderer_->DisplayToWorld();
  double w[4];
  renderer_->GetWorldPoint(w);
  if (w[3] == 0) {
    return std::nullopt;
  }
  Vec3 p{w[0] / w[3], w[1] / w[3], w[2] / w[3]};
  const auto a = static_cast<std::size_t>(axis_);
  const Volume& v = *volume_;
  p[a] = v.origin[a] + static_cast<double>(index_) * v.spacing[a];
  for (std::size_t k = 0; k < 3; ++k) {
    const double i = (p[k] - v.origin[k]) / v.spacing[k];
    if (i < -0.5 || i > static_cast<double>(v.dims[k]) - 0.5) {
      return std::nullopt;
    }
  }
  return p;
}

std::int64_t SliceScene::slice_of(const Vec3& point) const {
  if (volume_ == nullptr) {
    return 0;
  }
  const auto a = static_cast<std::size_t>(axis_);
  return std::clamp<std::int64_t>(
      std::llround((point[a] - volume_->origin[a]) / volume_->spacing[a]), 0, slice_count() - 1);
}

void SliceScene::reset_camera() {
  if (volume_ == nullptr) {
    return;
  }
  vtkCamera* camera = renderer_->GetActiveCamera();
  camera->ParallelProjectionOn();
  const Volume& v = *volume_;
  Vec3 centre{}, extent{};
  for (std::size_t k = 0; k < 3; ++k) {
    extent[k] = static_cast<double>(v.dims[k]) * v.spacing[k];
    centre[k] = v.origin[k] + 0.5 * (static_cast<double>(v.dims[k]) - 1) * v.spacing[k];
  }
  camera->SetFocalPoint(centre.data());
  const double far = 2 * std::max({extent[0], extent[1], extent[2]});
  switch (axis_) {
    case SliceAxis::axial:  // from above, y up on screen
      camera->SetPosition(centre[0], centre[1], centre[2] + far);
      camera->SetViewUp(0, 1, 0);
      break;
    case SliceAxis::coronal:  // from the front (−y), z up
      camera->SetPosition(centre[0], centre[1] - far, centre[2]);
      camera->SetViewUp(0, 0, 1);
      break;
    case SliceAxis::sagittal:  // from +x, z up
      camera->SetPosition(centre[0] + far, centre[1], centre[2]);
      camera->SetViewUp(0, 0, 1);
      break;
  }
  const auto [ua, va] = in_plane_axes(axis_);
  camera->SetParallelScale(0.55 * std::max(extent[ua], extent[va]));
  renderer_->ResetCameraClippingRange();
  camera->SetClippingRange(0.1 * far, 3 * far);
}

}  // namespace burrow::scene
