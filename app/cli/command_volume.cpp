// volume: inspect and convert 3D images (TIFF stack, folder of slices, raw, HDF5).

#include <iostream>
#include <nlohmann/json.hpp>

#include "burrow/error.h"
#include "burrow/io/png.h"
#include "burrow/io/volume_io.h"
#include "commands.h"
#include "output_guard.h"

namespace burrow::cli {

Command add_volume_command(CLI::App& app, const GlobalOptions& global) {
  auto* cmd = app.add_subcommand("volume", "inspect or convert a 3D image");
  cmd->require_subcommand(1);
  struct Options {
    std::string input, output, dataset = "volume";
    double voxel_size_mm = 0;
    bool json = false, big_tiff = false, labels = false;
    std::string axis = "z";
    std::int64_t index = -1;
  };
  auto o = std::make_shared<Options>();
  auto* info = cmd->add_subcommand("info", "print dimensions, voxel type and voxel size");
  info->add_option("FILE", o->input, "TIFF stack, folder of slices, .raw or .h5")->required();
  CLI::Option* info_size =
      info->add_option("--voxel-size", o->voxel_size_mm, "voxel size in mm (overrides metadata)");
  info->add_option("--dataset", o->dataset, "dataset inside an HDF5 file")->capture_default_str();
  info->add_flag("--json", o->json, "machine-readable output");
  auto* convert = cmd->add_subcommand("convert", "convert between formats, slice by slice");
  convert->add_option("IN", o->input, "input volume")->required();
  convert->add_option("OUT", o->output, "output volume (format from the name)")->required();
  CLI::Option* convert_size = convert->add_option("--voxel-size", o->voxel_size_mm,
                                                  "voxel size in mm (required without metadata)");
  convert->add_option("--dataset", o->dataset, "dataset inside HDF5 input and output")
      ->capture_default_str();
  convert->add_flag("--bigtiff", o->big_tiff, "write BigTIFF even below 4 GB");
  auto* slice = cmd->add_subcommand("slice", "write a picture (PNG) of one slice");
  slice->add_option("FILE", o->input, "the volume")->required();
  slice->add_option("--out", o->output, "PNG file")->required();
  slice->add_option("--axis", o->axis, "x, y or z")
      ->check(CLI::IsMember({"x", "y", "z"}))
      ->capture_default_str();
  slice->add_option("--index", o->index, "slice index (default: the middle)");
  slice->add_flag("--labels", o->labels, "colour labels instead of windowing grey values");
  slice->add_option("--dataset", o->dataset, "dataset inside an HDF5 file")->capture_default_str();

  return {
      cmd, [o, info, slice, info_size, convert_size, &global] {
        if (slice->parsed() || !info->parsed())
          refuse_overwriting(slice->parsed() ? "volume slice" : "volume convert",
                             {{slice->parsed() ? "FILE" : "IN", o->input}},
                             {{slice->parsed() ? "--out" : "OUT", o->output}});
        if (slice->parsed()) {
          io::ReadOptions options;
          options.hdf5_dataset = o->dataset;
          if (!io::probe_volume(o->input, options).spacing)
            options.voxel_size_mm = 1.0;  // a picture needs none
          const Volume v = io::read_volume(o->input, options);
          const auto axis = o->axis == "x"   ? io::SliceAxis::x
                            : o->axis == "y" ? io::SliceAxis::y
                                             : io::SliceAxis::z;
          const std::int64_t index = o->index >= 0 ? o->index : v.dims[static_cast<int>(axis)] / 2;
          io::write_slice_png(v, axis, index, o->labels, o->output);
          return 0;
        }
        io::ReadOptions read;
        read.hdf5_dataset = o->dataset;
        if ((info->parsed() ? info_size : convert_size)->count() > 0) {
          read.voxel_size_mm = o->voxel_size_mm;
        }
        auto reader = io::open_volume(o->input, read);
        const io::VolumeInfo& v = reader->info();
        if (info->parsed()) {
          nlohmann::json j{{"path", o->input},
                           {"format", io::volume_format_name(v.format)},
                           {"dims", {v.dims[0], v.dims[1], v.dims[2]}},
                           {"type", voxel_type_name(v.type)},
                           {"bytes", v.slice_bytes() * static_cast<std::size_t>(v.dims[2])},
                           {"big_tiff", v.big_tiff}};
          if (v.spacing) {
            j["voxel_size_mm"] = {(*v.spacing)[0] * 1e3, (*v.spacing)[1] * 1e3,
                                  (*v.spacing)[2] * 1e3};
            j["voxel_size_source"] = v.spacing_source;
          } else {
            j["voxel_size_mm"] = nullptr;
          }
          if (o->json) {
            std::cout << j.dump(2) << "\n";
          } else {
            std::cout << o->input << ": " << j["format"].get<std::string>() << ", " << v.dims[0]
                      << "×" << v.dims[1] << "×" << v.dims[2] << " " << voxel_type_name(v.type)
                      << ", voxel size "
                      << (v.spacing ? std::to_string((*v.spacing)[0] * 1e3) + " mm (" +
                                          v.spacing_source + ")"
                                    : std::string("unknown"))
                      << "\n";
          }
          return 0;
        }
        if (!v.spacing) {
          throw FileError("'" + o->input +
                          "': the voxel size is not in the file's metadata; give --voxel-size MM");
        }
        io::WriteOptions write;
        write.big_tiff = o->big_tiff;
        write.hdf5_dataset = o->dataset;
        auto writer = io::create_volume(o->output, v, write);
        TerminalProgress sink(global.verbosity(), CancelToken{});
        Progress progress = sink.progress();
        progress.begin_step("converting");
        std::vector<std::byte> buffer(v.slice_bytes());
        for (std::int64_t z = 0; z < v.dims[2]; ++z) {
          progress.check_cancelled();
          reader->read_slice(z, buffer);
          writer->write_slice(buffer);
          progress.update(double(z + 1) / double(v.dims[2]),
                          std::to_string(z + 1) + "/" + std::to_string(v.dims[2]));
        }
        writer->finish();
        return 0;
      }};
}

}  // namespace burrow::cli
