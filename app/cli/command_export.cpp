// export: a project's grains, contacts and avatars in formats other tools read.

#include <cstdio>
#include <iostream>
#include <sstream>
#include <vector>

#include "burrow/avatar/surface_mesh.h"
#include "burrow/error.h"
#include "burrow/io/atomic_file.h"
#include "burrow/io/grain_csv.h"
#include "burrow/io/lsdem_morphology.h"
#include "burrow/io/mesh_io.h"
#include "burrow/io/project_file.h"
#include "burrow/io/removal_import.h"
#include "burrow/io/tunnel_export.h"
#include "burrow/io/vdb_export.h"
#include "commands.h"
#include "output_guard.h"
#include "project_update.h"
#include "terminal_progress.h"

namespace burrow::cli {

Command add_export_command(CLI::App& app, const GlobalOptions& global) {
  auto* cmd = app.add_subcommand(
      "export", "export a project's grains, contacts and avatars (CSV, STL, VTP, VDB, LS-DEM)");
  struct Options {
    std::string project, csv, contacts, stl, vtp, vdb, lsdem, tunnels_dir, knots, tunnels_vtp,
        porosity;
    double voxel_size_mm = 0;
    int mesh_stride = 2;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("--project", o->project, "the .burrow project")->required();
  cmd->add_option("--grains-csv", o->csv, "one row per grain with every measurement");
  cmd->add_option("--contacts-csv", o->contacts, "one row per pair of touching grains");
  cmd->add_option("--porosity-csv", o->porosity, "the porosity field: one row per window (mm)");
  cmd->add_option("--stl", o->stl, "avatar surfaces as one binary STL (mm)");
  cmd->add_option("--vtp", o->vtp, "avatar surfaces as VTK PolyData (m, cell array grain_id)");
  cmd->add_option("--mesh-stride", o->mesh_stride,
                  "use every N-th level-set sample for --stl/--vtp (N² fewer triangles)")
      ->check(CLI::Range(1, 8))
      ->capture_default_str();
  cmd->add_option("--vdb", o->vdb, "avatars as OpenVDB level sets, one grid per grain");
  cmd->add_option("--lsdem", o->lsdem, "a directory of Caltech LS-DEM morphology files");
  cmd->add_option("--tunnels-csv", o->tunnels_dir, "a directory of tunnel_<id>.csv (mm, degrees)");
  cmd->add_option("--knots-json", o->knots, "every tunnel's knots (mm) as JSON");
  cmd->add_option("--tunnels-vtp", o->tunnels_vtp,
                  "the tunnel splines and knots as VTK PolyData (m, angle and radius per point)");
  cmd->add_option("--voxel-size", o->voxel_size_mm,
                  "voxel size in mm for --lsdem (default: the reference scan's)");
  return {
      cmd, [o, &global] {
        if (o->csv.empty() && o->contacts.empty() && o->stl.empty() && o->vtp.empty() &&
            o->vdb.empty() && o->lsdem.empty() && o->tunnels_dir.empty() && o->knots.empty() &&
            o->tunnels_vtp.empty() && o->porosity.empty()) {
          throw ParameterError(
              "export: nothing to write; give --grains-csv, --contacts-csv, --porosity-csv, "
              "--stl, --vtp, --vdb, --lsdem, --tunnels-csv, --knots-json or --tunnels-vtp");
        }
        const std::vector<NamedPath> outputs{{"--grains-csv", o->csv},
                                             {"--contacts-csv", o->contacts},
                                             {"--porosity-csv", o->porosity},
                                             {"--stl", o->stl},
                                             {"--vtp", o->vtp},
                                             {"--vdb", o->vdb},
                                             {"--lsdem", o->lsdem},
                                             {"--tunnels-csv", o->tunnels_dir},
                                             {"--knots-json", o->knots},
                                             {"--tunnels-vtp", o->tunnels_vtp}};
        refuse_overwriting("export", {{"--project", o->project}}, outputs);
        TerminalProgress sink(global.verbosity(), CancelToken{});
        Progress progress = sink.progress();
        const Project p = io::load_project(o->project, progress.sub_range(0, 0.2));
        refuse_overwriting("export", scans_of(p), outputs);
        const bool wants_tunnels =
            !o->tunnels_dir.empty() || !o->knots.empty() || !o->tunnels_vtp.empty();
        if (wants_tunnels && p.tunnels.empty())
          throw FileError("'" + o->project + "': has no tunnels (run burrow-cli tunnels first)");
        if (!o->porosity.empty()) {
          if (!p.porosity.measured())
            throw FileError("'" + o->project +
                            "': has no porosity field (run burrow-cli segment on its scan)");
          io::write_file_atomically(o->porosity, io::porosity_csv(p.porosity));
        }
        if (!o->tunnels_dir.empty())
          io::write_tunnel_csvs(p.tunnels, o->tunnels_dir);
        if (!o->knots.empty())
          io::write_file_atomically(o->knots, io::knots_json(p.tunnels));
        if (!o->tunnels_vtp.empty())
          io::write_file_atomically(o->tunnels_vtp, io::tunnels_vtp(p.tunnels));
        if (p.grains.size() == 0) {
          throw FileError("'" + o->project + "': has no grains (run burrow-cli segment first)");
        }
        const bool wants_avatars =
            !o->stl.empty() || !o->vtp.empty() || !o->vdb.empty() || !o->lsdem.empty();
        if (wants_avatars && p.avatars.size() == 0) {
          throw FileError("'" + o->project +
                          "': has no avatars (run burrow-cli segment without --no-avatars)");
        }
        if (!o->csv.empty())
          io::write_file_atomically(o->csv, io::grains_csv(p));
        if (!o->contacts.empty())
          io::write_file_atomically(o->contacts, io::contacts_csv(p.contacts));
        if (!o->stl.empty() || !o->vtp.empty()) {
          progress.begin_step("meshing avatar surfaces");
          const avatar::TriangleMesh mesh = avatar::avatar_surfaces(p.avatars, o->mesh_stride);
          if (!o->stl.empty())
            io::write_stl(mesh, o->stl);
          if (!o->vtp.empty())
            io::write_vtp(mesh, o->vtp);
        }
        if (!o->vdb.empty())
          io::write_vdb(p.avatars, o->vdb, progress.sub_range(0.4, 0.7));
        if (!o->lsdem.empty()) {
          double voxel = o->voxel_size_mm * 1e-3;
          if (o->voxel_size_mm == 0 && !p.scans.empty())
            voxel = p.scans.front().volume.spacing[0];
          io::write_lsdem_morphologies(p.avatars, o->lsdem, voxel, progress.sub_range(0.7, 1.0));
        }
        sink.finish();
        return 0;
      }};
}

Command add_import_command(CLI::App& app, const GlobalOptions& global) {
  auto* cmd = app.add_subcommand(
      "import",
      "make a project from data made elsewhere: LS-DEM avatars, or removal data for tunnels");
  struct Options {
    std::string lsdem, removals, positions, flags, out;
    double voxel_size_mm = 0;
    std::size_t max_frames = 0;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("--lsdem", o->lsdem, "directory with morph_1.dat, morph_2.dat, …");
  cmd->add_option("--removals", o->removals, "CSV id,x,y,z,removed_scan (voxels; −1 never)");
  cmd->add_option("--positions", o->positions, "the authors' format: x y z per grain (voxels)");
  cmd->add_option("--flags", o->flags, "the authors' format: 0/1 per grain and scan");
  cmd->add_option("--max-frames", o->max_frames, "ignore flag columns after this many");
  cmd->add_option("--voxel-size", o->voxel_size_mm, "the files' voxel size in mm")->required();
  cmd->add_option("--out", o->out, "the project to write (.burrow)")->required();
  return {cmd, [o, &global] {
            TerminalProgress sink(global.verbosity(), CancelToken{});
            Progress progress = sink.progress();
            const int sources = (o->lsdem.empty() ? 0 : 1) + (o->removals.empty() ? 0 : 1) +
                                (o->positions.empty() && o->flags.empty() ? 0 : 1);
            if (sources != 1)
              throw ParameterError(
                  "import: give one of --lsdem DIR, --removals FILE.csv, or --positions FILE "
                  "--flags FILE");
            if (!o->positions.empty() != !o->flags.empty())
              throw ParameterError("import: --positions and --flags go together");
            if (!(o->voxel_size_mm > 0))
              throw ParameterError("import: --voxel-size " + std::to_string(o->voxel_size_mm) +
                                   " mm; expected a positive size");
            const double voxel = o->voxel_size_mm * 1e-3;
            refuse_overwriting("import",
                               {{"--lsdem", o->lsdem},
                                {"--removals", o->removals},
                                {"--positions", o->positions},
                                {"--flags", o->flags}},
                               {{"--out", o->out}});
            const ProjectUpdate update("import", o->out);
            Project project;
            std::string source;
            if (!o->lsdem.empty()) {
              source = std::filesystem::absolute(o->lsdem).string() + " (LS-DEM morphologies)";
              project = io::project_from_avatars(
                  io::read_lsdem_morphologies(o->lsdem, voxel, progress.sub_range(0, 0.8)));
              project.name = std::filesystem::path(o->lsdem).filename().string();
            } else {
              const io::RemovalData data =
                  o->removals.empty()
                      ? io::read_removal_flags(o->positions, o->flags, voxel, o->max_frames)
                      : io::read_removal_csv(o->removals, voxel);
              project = io::project_from_removals(data);
              const std::string first = o->removals.empty() ? o->flags : o->removals;
              project.name = std::filesystem::path(first).stem().string();
              source = std::filesystem::absolute(first).string() + " (removal data)";
              project.set_provenance(make_provenance("track", project.parameters, {source}));
            }
            project.set_provenance(make_provenance("import", project.parameters, {source}));
            update.save(project, progress.sub_range(0.8, 1.0));
            sink.finish();
            if (global.verbosity() != Verbosity::quiet)
              std::cout << "wrote " << o->out << ": " << project.grains.size() << " grains, "
                        << project.avatars.size() << " avatars\n";
            return 0;
          }};
}

}  // namespace burrow::cli
