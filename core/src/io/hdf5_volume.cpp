// Volumes stored as a 3D dataset (z, y, x) inside an HDF5 file, with an attribute
// `voxel_size_mm` (3 values, x y z) when the voxel size is known and `origin_mm` (the
// centre of voxel 0, 0, 0).

#include <cstring>

#include "burrow/error.h"
#include "burrow/io/atomic_file.h"
#include "hdf5_file.h"
#include "volume_backends.h"

namespace burrow::io::detail {

namespace {

namespace fs = std::filesystem;
using h5::Handle;

hid_t memory_type(VoxelType t) {
  switch (t) {
    case VoxelType::uint8:
      return H5T_NATIVE_UINT8;
    case VoxelType::uint16:
      return H5T_NATIVE_UINT16;
    case VoxelType::float32:
      return H5T_NATIVE_FLOAT;
    case VoxelType::uint32:
      return H5T_NATIVE_UINT32;
  }
  return H5T_NATIVE_UINT8;
}

class Hdf5VolumeReader : public VolumeReader {
 public:
  Hdf5VolumeReader(const fs::path& path, const std::string& dataset) : ctx_{path.string()} {
    h5::QuietErrors quiet;
    if (H5Fis_hdf5(path.c_str()) <= 0) {
      H5Eclear2(H5E_DEFAULT);
      throw FileError("'" + path.string() + "': not an HDF5 file");
    }
    file_ = Handle(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
    if (!file_.valid())
      ctx_.fail("cannot be opened (truncated or damaged HDF5 file)");
    if (!h5::exists(file_.get(), dataset))
      ctx_.fail("has no dataset '" + dataset + "'");
    set_ = Handle(H5Dopen2(file_.get(), dataset.c_str(), H5P_DEFAULT), H5Dclose);
    if (!set_.valid())
      ctx_.fail("cannot open dataset '" + dataset + "'");
    Handle space(H5Dget_space(set_.get()), H5Sclose);
    if (H5Sget_simple_extent_ndims(space.get()) != 3) {
      ctx_.fail("dataset '" + dataset + "' is not three-dimensional (z, y, x)");
    }
    hsize_t dims[3];
    H5Sget_simple_extent_dims(space.get(), dims, nullptr);
    info_.dims = {static_cast<std::int64_t>(dims[2]), static_cast<std::int64_t>(dims[1]),
                  static_cast<std::int64_t>(dims[0])};
    Handle type(H5Dget_type(set_.get()), H5Tclose);
    const auto cls = H5Tget_class(type.get());
    const auto size = H5Tget_size(type.get());
    const auto sign = H5Tget_sign(type.get());
    if (cls == H5T_INTEGER && sign == H5T_SGN_NONE && size == 1)
      info_.type = VoxelType::uint8;
    else if (cls == H5T_INTEGER && sign == H5T_SGN_NONE && size == 2)
      info_.type = VoxelType::uint16;
    else if (cls == H5T_INTEGER && sign == H5T_SGN_NONE && size == 4)
      info_.type = VoxelType::uint32;
    else if (cls == H5T_FLOAT && size == 4)
      info_.type = VoxelType::float32;
    else
      ctx_.fail("dataset '" + dataset +
                "' has a voxel type other than uint8, uint16, uint32 or float32");
    if (h5::has_attribute(set_.get(), "voxel_size_mm")) {
      const auto s = h5::read_doubles_attribute(ctx_, set_.get(), "voxel_size_mm", 3);
      info_.spacing = Vec3{s[0] * 1e-3, s[1] * 1e-3, s[2] * 1e-3};
      info_.spacing_source = "HDF5";
    }
    if (h5::has_attribute(set_.get(), "origin_mm")) {
      const auto o = h5::read_doubles_attribute(ctx_, set_.get(), "origin_mm", 3);
      info_.origin = {o[0] * 1e-3, o[1] * 1e-3, o[2] * 1e-3};
    }
    info_.path = path;
    info_.format = VolumeFormat::hdf5;
    checked_volume_bytes(path, info_.dims, info_.type);
  }

  void read_slice(std::int64_t z, std::span<std::byte> out) override {
    h5::QuietErrors quiet;
    h5::transfer_slice(ctx_, set_.get(), memory_type(info_.type), info_.dims[0], info_.dims[1], z,
                       out.data(), false);
  }

 private:
  h5::Context ctx_;
  Handle file_;
  Handle set_;
};

class Hdf5VolumeWriter : public VolumeWriter {
 public:
  Hdf5VolumeWriter(const fs::path& path, const VolumeInfo& g, const std::string& dataset)
      : replacement_(path), ctx_{path.string()}, geometry_(g) {
    h5::QuietErrors quiet;
    file_ =
        Handle(H5Fcreate(replacement_.temporary().c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT),
               h5::close_created_file);
    if (!file_.valid())
      ctx_.fail("cannot be created");
    const hsize_t dims[3] = {static_cast<hsize_t>(g.dims[2]), static_cast<hsize_t>(g.dims[1]),
                             static_cast<hsize_t>(g.dims[0])};
    Handle space(H5Screate_simple(3, dims, nullptr), H5Sclose);
    set_ = Handle(H5Dcreate2(file_.get(), dataset.c_str(), memory_type(g.type), space.get(),
                             H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                  H5Dclose);
    if (!set_.valid())
      ctx_.fail("cannot create dataset '" + dataset + "'");
    h5::write_attribute(
        ctx_, set_.get(), "voxel_size_mm",
        std::vector<double>{(*g.spacing)[0] * 1e3, (*g.spacing)[1] * 1e3, (*g.spacing)[2] * 1e3});
    h5::write_attribute(
        ctx_, set_.get(), "origin_mm",
        std::vector<double>{g.origin[0] * 1e3, g.origin[1] * 1e3, g.origin[2] * 1e3});
  }
  void write_slice(std::span<const std::byte> slice) override {
    h5::QuietErrors quiet;
    // HDF5 takes a non-const buffer for writing but does not modify it.
    h5::transfer_slice(ctx_, set_.get(), memory_type(geometry_.type), geometry_.dims[0],
                       geometry_.dims[1], z_, const_cast<std::byte*>(slice.data()), true);
    ++z_;
  }
  void finish() override {
    h5::QuietErrors quiet;
    if (z_ != geometry_.dims[2]) {
      throw FileError("'" + ctx_.file + "': " + std::to_string(z_) + " slices written, " +
                      std::to_string(geometry_.dims[2]) + " expected");
    }
    if (!set_.close() || !file_.close())
      ctx_.fail("cannot finish writing (disk full?)");
    replacement_.commit();
  }

 private:
  AtomicReplacement replacement_;
  h5::Context ctx_;
  VolumeInfo geometry_;
  Handle file_;
  Handle set_;
  std::int64_t z_ = 0;
};

}  // namespace

std::unique_ptr<VolumeReader> open_hdf5_volume(const fs::path& path, const std::string& dataset) {
  return std::make_unique<Hdf5VolumeReader>(path, dataset);
}
std::unique_ptr<VolumeWriter> create_hdf5_volume(const fs::path& path, const VolumeInfo& g,
                                                 const std::string& dataset) {
  return std::make_unique<Hdf5VolumeWriter>(path, g, dataset);
}

}  // namespace burrow::io::detail
