// export: tables of a project for spreadsheets and scripts.

#include <cstdio>
#include <sstream>

#include "burrow/error.h"
#include "burrow/io/atomic_file.h"
#include "burrow/io/project_file.h"
#include "burrow/segment/grain_shape.h"
#include "commands.h"

namespace burrow::cli {

Command add_export_command(CLI::App& app, const GlobalOptions&) {
  auto* cmd = app.add_subcommand("export", "export a project's grain table as CSV");
  struct Options {
    std::string project, csv;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("--project", o->project, "the .burrow project")->required();
  cmd->add_option("--grains-csv", o->csv, "write one row per grain (atomically)")->required();
  return {cmd, [o] {
            const Project p = io::load_project(o->project);
            if (p.grains.size() == 0) {
              throw FileError("'" + o->project + "': has no grains (run burrow-cli segment first)");
            }
            const double density = p.parameters.dem.density;
            std::ostringstream out;
            out << "id,voxels,volume_mm3,equivalent_radius_mm,radius_mm,x_mm,y_mm,z_mm,"
                   "axis_a_mm,axis_b_mm,axis_c_mm,elongation,flatness,removal_frame,flags\n";
            char line[512];
            for (std::size_t r = 0; r < p.grains.size(); ++r) {
              const auto& g = p.grains;
              const auto shape =
                  segment::shape_descriptors(g.principal_inertia[r], density * g.volume[r]);
              const int removal =
                  r < p.excavation.removal_frame.size() ? p.excavation.removal_frame[r] : -1;
              std::snprintf(
                  line, sizeof line,
                  "%u,%lld,%.6g,%.6g,%.6g,%.6f,%.6f,%.6f,%.6g,%.6g,%.6g,%.4f,%.4f,%d,%u\n", g.id[r],
                  static_cast<long long>(g.voxel_count[r]), g.volume[r] * 1e9,
                  g.equivalent_radius[r] * 1e3, g.radius[r] * 1e3, g.centroid[r][0] * 1e3,
                  g.centroid[r][1] * 1e3, g.centroid[r][2] * 1e3, shape.axes[0] * 1e3,
                  shape.axes[1] * 1e3, shape.axes[2] * 1e3, shape.elongation, shape.flatness,
                  removal, g.flags[r]);
              out << line;
            }
            io::write_file_atomically(o->csv, out.str());
            return 0;
          }};
}

}  // namespace burrow::cli
