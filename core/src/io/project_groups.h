#pragma once
// Groups of the project file that other HDF5 files of Burrow share (the synthetic
// experiments' truth.h5 stores its grains and container the same way).

#include "burrow/model/project.h"
#include "hdf5_file.h"

namespace burrow::io {

void write_container(const h5::Context& ctx, hid_t file, const Container& container);
void write_grains(const h5::Context& ctx, hid_t file, const GrainTable& table);
/// Empty values when the group is absent.
Container read_container(const h5::Context& ctx, hid_t file);
GrainTable read_grains(const h5::Context& ctx, hid_t file);

}  // namespace burrow::io
