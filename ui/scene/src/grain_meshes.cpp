#include "burrow/scene/grain_meshes.h"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkFloatArray.h>
#include <vtkFlyingEdges3D.h>
#include <vtkIdTypeArray.h>
#include <vtkImageData.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataNormals.h>
#include <vtkSphereSource.h>
#include <vtkTriangleFilter.h>
#include <vtkUnsignedIntArray.h>

#include <algorithm>
#include <array>
#include <cassert>
#include <unordered_map>

namespace burrow::scene {

namespace {

using Matrix3 = std::array<double, 9>;

Matrix3 rotation_matrix(const Quat& q) {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  return {1 - 2 * (y * y + z * z), 2 * (x * y - w * z),     2 * (x * z + w * y),
          2 * (x * y + w * z),     1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
          2 * (x * z - w * y),     2 * (y * z + w * x),     1 - 2 * (x * x + y * y)};
}

// Triangles and normals of a closed surface, appended to the flat arrays.
void append_mesh(vtkPolyData* surface, std::vector<float>& points, std::vector<float>& normals,
                 std::vector<std::uint32_t>& triangles) {
  vtkNew<vtkPolyDataNormals> with_normals;
  with_normals->SetInputData(surface);
  with_normals->SplittingOff();
  with_normals->ConsistencyOn();
  with_normals->AutoOrientNormalsOn();
  with_normals->Update();
  vtkPolyData* mesh = with_normals->GetOutput();
  auto* n = mesh->GetPointData()->GetNormals();
  for (vtkIdType p = 0; p < mesh->GetNumberOfPoints(); ++p) {
    std::array<double, 3> x{}, nx{0, 0, 1};
    mesh->GetPoint(p, x.data());
    if (n != nullptr) {
      n->GetTuple(p, nx.data());
    }
    points.insert(points.end(), {float(x[0]), float(x[1]), float(x[2])});
    normals.insert(normals.end(), {float(nx[0]), float(nx[1]), float(nx[2])});
  }
  vtkCellArray* polys = mesh->GetPolys();
  vtkNew<vtkIdList> cell;
  for (polys->InitTraversal(); polys->GetNextCell(cell) != 0;) {
    if (cell->GetNumberOfIds() == 3) {
      for (int k = 0; k < 3; ++k) {
        triangles.push_back(static_cast<std::uint32_t>(cell->GetId(k)));
      }
    }
  }
}

}  // namespace

GrainMeshes::GrainMeshes(const Project& project, int cells_per_radius, Progress progress) {
  const GrainTable& grains = project.grains;
  const AvatarSet& avatars = project.avatars;
  std::unordered_map<std::uint32_t, std::size_t> avatar_of_id;
  for (std::size_t a = 0; a < avatars.size(); ++a) {
    avatar_of_id.emplace(avatars.grain_id[a], a);
  }
  reference_.position.resize(grains.size());
  reference_.orientation.resize(grains.size());
  reference_.present.assign(grains.size(), 1);

  vtkNew<vtkSphereSource> unit_sphere;
  unit_sphere->SetRadius(1.0);
  unit_sphere->SetThetaResolution(16);
  unit_sphere->SetPhiResolution(10);
  unit_sphere->Update();

  progress.begin_step("meshing grain surfaces");
  for (std::size_t row = 0; row < grains.size(); ++row) {
    if (row % 64 == 0) {
      progress.check_cancelled();
      progress.update(double(row) / double(std::max<std::size_t>(1, grains.size())));
    }
    const auto it = avatar_of_id.find(grains.id[row]);
    if (it != avatar_of_id.end()) {
      const AvatarView v = avatars.view(it->second);
      // Every stride-th sample of the signed distance (still a signed distance): about
      // cells_per_radius cells across a radius, whatever resolution the avatar has.
      const double radius_cells = v.bounding_radius / v.grid_spacing;
      const auto stride = static_cast<std::int64_t>(
          std::max(1.0, std::floor(radius_cells / std::max(2, cells_per_radius))));
      std::array<std::int64_t, 3> dims{};
      // Rounded up, the last coarse sample clamped onto the last fine one, so that the
      // margin of the avatar's grid is never cut off.
      for (int i = 0; i < 3; ++i) {
        dims[i] = (v.grid_dims[i] - 1 + stride - 1) / stride + 1;
      }
      const auto fine = [&](std::int64_t coarse, int axis) {
        return std::min(coarse * stride, v.grid_dims[axis] - 1);
      };
      vtkNew<vtkImageData> grid;
      grid->SetDimensions(static_cast<int>(dims[0]), static_cast<int>(dims[1]),
                          static_cast<int>(dims[2]));
      const double spacing = v.grid_spacing * static_cast<double>(stride);
      grid->SetSpacing(spacing, spacing, spacing);
      grid->SetOrigin(v.grid_origin[0], v.grid_origin[1], v.grid_origin[2]);
      vtkNew<vtkFloatArray> phi;
      phi->SetNumberOfValues(static_cast<vtkIdType>(dims[0] * dims[1] * dims[2]));
      float* out = phi->GetPointer(0);
      for (std::int64_t z = 0; z < dims[2]; ++z) {
        for (std::int64_t y = 0; y < dims[1]; ++y) {
          for (std::int64_t x = 0; x < dims[0]; ++x) {
            *out++ = v.phi[static_cast<std::size_t>(
                (fine(z, 2) * v.grid_dims[1] + fine(y, 1)) * v.grid_dims[0] + fine(x, 0))];
          }
        }
      }
      grid->GetPointData()->SetScalars(phi);
      vtkNew<vtkFlyingEdges3D> contour;
      contour->SetInputData(grid);
      contour->SetValue(0, 0.0);
      contour->ComputeNormalsOff();
      contour->ComputeScalarsOff();
      contour->Update();
      append_mesh(contour->GetOutput(), points_, normals_, triangles_);
      reference_.position[row] = v.center_of_mass;
      reference_.orientation[row] = v.orientation;
    } else {
      vtkNew<vtkPolyData> sphere;
      sphere->DeepCopy(unit_sphere->GetOutput());
      const double r = grains.equivalent_radius[row];
      vtkPoints* p = sphere->GetPoints();
      for (vtkIdType k = 0; k < p->GetNumberOfPoints(); ++k) {
        std::array<double, 3> x{};
        p->GetPoint(k, x.data());
        p->SetPoint(k, r * x[0], r * x[1], r * x[2]);
      }
      append_mesh(sphere, points_, normals_, triangles_);
      reference_.position[row] = grains.centroid[row];
      reference_.orientation[row] = Quat{1, 0, 0, 0};
    }
    point_offset_.push_back(points_.size() / 3);
    triangle_offset_.push_back(triangles_.size() / 3);
  }
  progress.update(1.0);
}

GrainPoses GrainMeshes::simulated(const SimulationFrame& frame) const {
  GrainPoses poses = reference_;
  std::fill(poses.present.begin(), poses.present.end(), 0);
  for (std::size_t k = 0; k < frame.grain_rows.size(); ++k) {
    const std::uint32_t row = frame.grain_rows[k];
    if (row < poses.present.size()) {
      poses.present[row] = 1;
      poses.position[row] = frame.position[k];
      poses.orientation[row] = frame.orientation[k];
    }
  }
  return poses;
}

vtkSmartPointer<vtkPolyData> GrainMeshes::assemble(const GrainPoses& poses,
                                                   std::span<const std::uint8_t> select,
                                                   std::span<const float> value) const {
  const std::size_t n = grain_count();
  assert(poses.present.size() == n && (select.empty() || select.size() == n) &&
         (value.empty() || value.size() == n));
  std::size_t vertices = 0, triangles = 0;
  for (std::size_t g = 0; g < n; ++g) {
    if (poses.present[g] != 0 && (select.empty() || select[g] != 0)) {
      vertices += point_offset_[g + 1] - point_offset_[g];
      triangles += triangle_offset_[g + 1] - triangle_offset_[g];
    }
  }
  vtkNew<vtkFloatArray> xyz, nxyz, values;
  xyz->SetNumberOfComponents(3);
  xyz->SetNumberOfTuples(static_cast<vtkIdType>(vertices));
  nxyz->SetName("Normals");
  nxyz->SetNumberOfComponents(3);
  nxyz->SetNumberOfTuples(static_cast<vtkIdType>(vertices));
  values->SetName("value");
  values->SetNumberOfTuples(static_cast<vtkIdType>(triangles));
  vtkNew<vtkUnsignedIntArray> rows;  // for picking: which grain a triangle belongs to
  rows->SetName("grain_row");
  rows->SetNumberOfValues(static_cast<vtkIdType>(triangles));
  vtkNew<vtkIdTypeArray> offsets, connectivity;
  offsets->SetNumberOfValues(static_cast<vtkIdType>(triangles + 1));
  connectivity->SetNumberOfValues(static_cast<vtkIdType>(3 * triangles));
  float* x = xyz->GetPointer(0);
  float* nx = nxyz->GetPointer(0);
  vtkIdType* off = offsets->GetPointer(0);
  vtkIdType* conn = connectivity->GetPointer(0);
  std::size_t v_out = 0, t_out = 0;
  for (std::size_t g = 0; g < n; ++g) {
    if (poses.present[g] == 0 || (!select.empty() && select[g] == 0)) {
      continue;
    }
    const Matrix3 R = rotation_matrix(poses.orientation[g]);
    const Vec3& t = poses.position[g];
    const std::size_t v0 = v_out;
    for (std::uint64_t p = point_offset_[g]; p < point_offset_[g + 1]; ++p, ++v_out) {
      const float* a = &points_[3 * p];
      const float* b = &normals_[3 * p];
      for (int i = 0; i < 3; ++i) {
        x[3 * v_out + i] =
            static_cast<float>(R[3 * i] * a[0] + R[3 * i + 1] * a[1] + R[3 * i + 2] * a[2] + t[i]);
        nx[3 * v_out + i] =
            static_cast<float>(R[3 * i] * b[0] + R[3 * i + 1] * b[1] + R[3 * i + 2] * b[2]);
      }
    }
    const float v = value.empty() ? 0.0F : value[g];
    for (std::uint64_t tri = triangle_offset_[g]; tri < triangle_offset_[g + 1]; ++tri, ++t_out) {
      off[t_out] = static_cast<vtkIdType>(3 * t_out);
      for (int k = 0; k < 3; ++k) {
        conn[3 * t_out + k] = static_cast<vtkIdType>(v0 + triangles_[3 * tri + k]);
      }
      values->SetValue(static_cast<vtkIdType>(t_out), v);
      rows->SetValue(static_cast<vtkIdType>(t_out), static_cast<unsigned>(g));
    }
  }
  off[triangles] = static_cast<vtkIdType>(3 * triangles);
  vtkNew<vtkPoints> points;
  points->SetData(xyz);
  vtkNew<vtkCellArray> polys;
  polys->SetData(offsets, connectivity);
  auto mesh = vtkSmartPointer<vtkPolyData>::New();
  mesh->SetPoints(points);
  mesh->SetPolys(polys);
  mesh->GetPointData()->SetNormals(nxyz);
  mesh->GetCellData()->SetScalars(values);
  mesh->GetCellData()->AddArray(rows);
  return mesh;
}

}  // namespace burrow::scene
