// burrow_tile_project IN.burrow NX NY NZ OUT.burrow
//
// Writes a project whose grains and avatars are NX×NY×NZ copies of IN's, side by side
// (each copy shifted by the extent of IN's grains): a paper-scale project (60,000 real
// avatars from the 3,000-grain demo, 4×5×1) for measuring the app's 3D view and the time
// to open it, without segmenting a 60,000-grain scan. Scans, removals, tunnels and
// simulation frames are not copied.

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <unordered_map>
#include <vector>

#include "burrow/error.h"
#include "burrow/io/project_file.h"

int main(int argc, char** argv) {
  if (argc != 6) {
    std::fprintf(stderr, "usage: %s IN.burrow NX NY NZ OUT.burrow\n", argv[0]);
    return 2;
  }
  try {
    const burrow::Project in = burrow::io::load_project(argv[1]);
    const int n[3] = {std::atoi(argv[2]), std::atoi(argv[3]), std::atoi(argv[4])};
    if (n[0] < 1 || n[1] < 1 || n[2] < 1) {
      std::fprintf(stderr, "copies must be ≥ 1\n");
      return 2;
    }
    burrow::Vec3 low{1e9, 1e9, 1e9}, high{-1e9, -1e9, -1e9};
    for (const auto& c : in.grains.centroid) {
      for (int k = 0; k < 3; ++k) {
        low[k] = std::min(low[k], c[k]);
        high[k] = std::max(high[k], c[k]);
      }
    }
    burrow::Project out;
    out.name = in.name + " tiled";
    out.parameters = in.parameters;
    out.scans = {in.scans.front()};
    const std::size_t g = in.grains.size();
    const std::size_t copies = static_cast<std::size_t>(n[0] * n[1] * n[2]);
    out.grains.resize(g * copies);
    std::uint32_t next_id = 1;
    std::size_t row = 0;
    for (int i = 0; i < n[0]; ++i) {
      for (int j = 0; j < n[1]; ++j) {
        for (int k = 0; k < n[2]; ++k) {
          const burrow::Vec3 shift{i * (high[0] - low[0]) * 1.1, j * (high[1] - low[1]) * 1.1,
                                   k * (high[2] - low[2]) * 1.1};
          std::vector<std::uint32_t> new_id(g);
          for (std::size_t r = 0; r < g; ++r, ++row) {
            new_id[r] = next_id++;
            out.grains.id[row] = new_id[r];
            out.grains.voxel_count[row] = in.grains.voxel_count[r];
            out.grains.volume[row] = in.grains.volume[r];
            for (int d = 0; d < 3; ++d) {
              out.grains.centroid[row][d] = in.grains.centroid[r][d] + shift[d];
            }
            out.grains.principal_inertia[row] = in.grains.principal_inertia[r];
            out.grains.orientation[row] = in.grains.orientation[r];
            out.grains.radius[row] = in.grains.radius[r];
            out.grains.equivalent_radius[row] = in.grains.equivalent_radius[r];
            out.grains.bounding_box[row] = in.grains.bounding_box[r];
            out.grains.flags[row] = in.grains.flags[r];
            out.grains.surface_area[row] = in.grains.surface_area[r];
            out.grains.sphericity[row] = in.grains.sphericity[r];
            out.grains.coordination[row] = in.grains.coordination[r];
          }
          std::unordered_map<std::uint32_t, std::uint32_t> id_of;
          for (std::size_t r = 0; r < g; ++r) {
            id_of[in.grains.id[r]] = new_id[r];
          }
          for (std::size_t a = 0; a < in.avatars.size(); ++a) {
            const burrow::AvatarView v = in.avatars.view(a);
            burrow::Vec3 com = v.center_of_mass;
            for (int d = 0; d < 3; ++d) {
              com[d] += shift[d];
            }
            out.avatars.append(id_of.at(v.grain_id), v.grid_dims, v.grid_spacing, v.grid_origin,
                               v.phi, v.nodes, v.mass, com, v.principal_inertia, v.orientation);
          }
        }
      }
    }
    burrow::io::save_project(out, argv[5]);
    std::printf("%zu grains, %zu avatars → %s\n", out.grains.size(), out.avatars.size(), argv[5]);
    return 0;
  } catch (const burrow::Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
