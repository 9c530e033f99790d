#include "burrow/avatar/surface_mesh.h"

#include <Eigen/Geometry>
#include <cmath>
#include <unordered_map>

namespace burrow::avatar {

namespace {

// Cube corners: bit 0 → +x, bit 1 → +y, bit 2 → +z.
constexpr std::array<std::array<int, 4>, 6> tetrahedra{
    {{0, 1, 3, 7}, {0, 1, 5, 7}, {0, 2, 3, 7}, {0, 2, 6, 7}, {0, 4, 5, 7}, {0, 4, 6, 7}}};

}  // namespace

void extract_surface(const LevelSetRef& full, std::uint32_t grain_id, TriangleMesh& mesh,
                     int stride) {
  // A strided view is a coarser grid of the same level set.
  std::vector<float> coarse;
  LevelSetRef grid = full;
  if (stride > 1) {
    const std::int64_t s = stride;
    grid.dims = {(full.dims[0] - 1) / s + 1, (full.dims[1] - 1) / s + 1,
                 (full.dims[2] - 1) / s + 1};
    grid.spacing = full.spacing * double(s);
    coarse.reserve(static_cast<std::size_t>(grid.dims[0] * grid.dims[1] * grid.dims[2]));
    for (std::int64_t k = 0; k < grid.dims[2]; ++k)
      for (std::int64_t j = 0; j < grid.dims[1]; ++j)
        for (std::int64_t i = 0; i < grid.dims[0]; ++i)
          coarse.push_back(full.phi[static_cast<std::size_t>(
              s * i + full.dims[0] * (s * j + full.dims[1] * s * k))]);
    grid.phi = coarse;
  }
  const std::int64_t nx = grid.dims[0], ny = grid.dims[1], nz = grid.dims[2];
  if (nx < 2 || ny < 2 || nz < 2)
    return;
  const auto span = static_cast<std::uint64_t>(2 + nx + nx * ny);
  std::unordered_map<std::uint64_t, std::uint32_t> vertex_of_edge;
  auto linear = [&](std::int64_t i, std::int64_t j, std::int64_t k) {
    return static_cast<std::uint64_t>(i + nx * (j + ny * k));
  };
  auto position = [&](std::uint64_t index) {
    const auto i = static_cast<std::int64_t>(index % static_cast<std::uint64_t>(nx));
    const auto j = static_cast<std::int64_t>((index / static_cast<std::uint64_t>(nx)) %
                                             static_cast<std::uint64_t>(ny));
    const auto k = static_cast<std::int64_t>(index / static_cast<std::uint64_t>(nx * ny));
    return Eigen::Vector3d(grid.origin[0] + grid.spacing * double(i),
                           grid.origin[1] + grid.spacing * double(j),
                           grid.origin[2] + grid.spacing * double(k));
  };
  // The vertex on the edge between samples a (inside) and b (outside).
  auto vertex = [&](std::uint64_t a, std::uint64_t b) {
    const std::uint64_t lo = std::min(a, b), hi = std::max(a, b);
    // Both samples are corners of one cell, so hi − lo < span: the key is unique.
    const std::uint64_t key = lo * span + (hi - lo);
    auto [it, inserted] =
        vertex_of_edge.try_emplace(key, static_cast<std::uint32_t>(mesh.vertices.size()));
    if (inserted) {
      const double fa = grid.phi[a], fb = grid.phi[b];
      const double t = fa / (fa - fb);
      const Eigen::Vector3d p = position(a) + t * (position(b) - position(a));
      mesh.vertices.push_back(
          {static_cast<float>(p[0]), static_cast<float>(p[1]), static_cast<float>(p[2])});
    }
    return it->second;
  };
  auto emit = [&](std::uint32_t v0, std::uint32_t v1, std::uint32_t v2,
                  const Eigen::Vector3d& outward) {
    const auto& a = mesh.vertices[v0];
    const auto& b = mesh.vertices[v1];
    const auto& c = mesh.vertices[v2];
    const Eigen::Vector3d e1(b[0] - a[0], b[1] - a[1], b[2] - a[2]);
    const Eigen::Vector3d e2(c[0] - a[0], c[1] - a[1], c[2] - a[2]);
    if (e1.cross(e2).dot(outward) >= 0)
      mesh.triangles.push_back({v0, v1, v2});
    else
      mesh.triangles.push_back({v0, v2, v1});
    mesh.triangle_grain.push_back(grain_id);
  };
  for (std::int64_t k = 0; k + 1 < nz; ++k)
    for (std::int64_t j = 0; j + 1 < ny; ++j)
      for (std::int64_t i = 0; i + 1 < nx; ++i) {
        std::array<std::uint64_t, 8> corner{};
        bool any_in = false, any_out = false;
        for (int c = 0; c < 8; ++c) {
          corner[c] = linear(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1));
          (grid.phi[corner[c]] < 0 ? any_in : any_out) = true;
        }
        if (!any_in || !any_out)
          continue;
        for (const auto& tet : tetrahedra) {
          std::array<std::uint64_t, 4> in{}, out{};
          int n_in = 0, n_out = 0;
          Eigen::Vector3d in_centre = Eigen::Vector3d::Zero(), out_centre = in_centre;
          for (int v : tet) {
            const std::uint64_t s = corner[v];
            if (grid.phi[s] < 0) {
              in[n_in++] = s;
              in_centre += position(s);
            } else {
              out[n_out++] = s;
              out_centre += position(s);
            }
          }
          if (n_in == 0 || n_out == 0)
            continue;
          const Eigen::Vector3d outward = out_centre / n_out - in_centre / n_in;
          if (n_in == 1) {
            emit(vertex(in[0], out[0]), vertex(in[0], out[1]), vertex(in[0], out[2]), outward);
          } else if (n_in == 3) {
            emit(vertex(in[0], out[0]), vertex(in[1], out[0]), vertex(in[2], out[0]), outward);
          } else {  // a quad between the two inside and the two outside samples
            const std::uint32_t a = vertex(in[0], out[0]), b = vertex(in[0], out[1]),
                                c = vertex(in[1], out[1]), d = vertex(in[1], out[0]);
            emit(a, b, c, outward);
            emit(a, c, d, outward);
          }
        }
      }
}

TriangleMesh avatar_surfaces(const AvatarSet& avatars, int stride) {
  TriangleMesh mesh;
  for (std::size_t a = 0; a < avatars.size(); ++a) {
    const AvatarView v = avatars.view(a);
    const std::size_t first = mesh.vertices.size();
    extract_surface(LevelSetRef::of(v), v.grain_id, mesh, stride);
    const Eigen::Quaterniond q(v.orientation[0], v.orientation[1], v.orientation[2],
                               v.orientation[3]);
    const Eigen::Matrix3d r = q.normalized().toRotationMatrix();
    const Eigen::Vector3d c(v.center_of_mass[0], v.center_of_mass[1], v.center_of_mass[2]);
    for (std::size_t i = first; i < mesh.vertices.size(); ++i) {
      auto& p = mesh.vertices[i];
      const Eigen::Vector3d w = r * Eigen::Vector3d(p[0], p[1], p[2]) + c;
      p = {static_cast<float>(w[0]), static_cast<float>(w[1]), static_cast<float>(w[2])};
    }
  }
  return mesh;
}

double enclosed_volume(const TriangleMesh& mesh) {
  double six_v = 0;
  for (const auto& t : mesh.triangles) {
    const auto& a = mesh.vertices[t[0]];
    const auto& b = mesh.vertices[t[1]];
    const auto& c = mesh.vertices[t[2]];
    six_v += Eigen::Vector3d(a[0], a[1], a[2])
                 .dot(Eigen::Vector3d(b[0], b[1], b[2]).cross(Eigen::Vector3d(c[0], c[1], c[2])));
  }
  return six_v / 6;
}

double surface_area(const TriangleMesh& mesh) {
  double area = 0;
  for (const auto& t : mesh.triangles) {
    const auto& a = mesh.vertices[t[0]];
    const auto& b = mesh.vertices[t[1]];
    const auto& c = mesh.vertices[t[2]];
    const Eigen::Vector3d e1(b[0] - a[0], b[1] - a[1], b[2] - a[2]);
    const Eigen::Vector3d e2(c[0] - a[0], c[1] - a[1], c[2] - a[2]);
    area += 0.5 * e1.cross(e2).norm();
  }
  return area;
}

}  // namespace burrow::avatar
