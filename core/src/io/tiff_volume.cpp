// Multi-page TIFF stacks and folders of 2D TIFF slices, through libtiff.

#include <tiffio.h>
#include <unistd.h>

#include <cstdarg>
#include <cstdio>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <regex>
#include <sstream>

#include "burrow/error.h"
#include "burrow/io/atomic_file.h"
#include "volume_backends.h"

namespace burrow::io::detail {

namespace {

namespace fs = std::filesystem;

// libtiff reports errors through a handler; with TIFFOpenExt it is per file, so messages
// land in the object that owns the file rather than in global state.
struct TiffMessages {
  std::string last_error;
};

int on_tiff_error(TIFF*, void* user, const char* module, const char* format, va_list args) {
  char text[512];
  std::vsnprintf(text, sizeof text, format, args);
  auto* messages = static_cast<TiffMessages*>(user);
  messages->last_error = (module != nullptr ? std::string(module) + ": " : std::string()) + text;
  return 1;
}

int on_tiff_warning(TIFF*, void*, const char*, const char*, va_list) {
  return 1;
}

struct TiffCloser {
  void operator()(TIFF* t) const { TIFFClose(t); }
};
using TiffHandle = std::unique_ptr<TIFF, TiffCloser>;

// Read modes pass "m": no memory mapping, so reading a large stack keeps the resident set
// at one page instead of mapping the whole file.
TiffHandle open_tiff(const fs::path& path, const char* mode, TiffMessages& messages) {
  TIFFOpenOptions* options = TIFFOpenOptionsAlloc();
  TIFFOpenOptionsSetErrorHandlerExtR(options, on_tiff_error, &messages);
  TIFFOpenOptionsSetWarningHandlerExtR(options, on_tiff_warning, &messages);
  TiffHandle tiff(TIFFOpenExt(path.c_str(), mode, options));
  TIFFOpenOptionsFree(options);
  return tiff;
}

[[noreturn]] void fail(const fs::path& path, const std::string& what, const TiffMessages& m) {
  throw FileError("'" + path.string() + "': " + what +
                  (m.last_error.empty() ? "" : " (libtiff: " + m.last_error + ")"));
}

// The layout of one TIFF page.
struct PageLayout {
  std::uint32_t width = 0, height = 0;
  std::uint16_t bits = 0, format = SAMPLEFORMAT_UINT, samples = 1, compression = 1, planar = 1;
  bool tiled = false;
  bool operator==(const PageLayout&) const = default;
};

PageLayout read_layout(TIFF* tiff) {
  PageLayout p;
  TIFFGetField(tiff, TIFFTAG_IMAGEWIDTH, &p.width);
  TIFFGetField(tiff, TIFFTAG_IMAGELENGTH, &p.height);
  TIFFGetFieldDefaulted(tiff, TIFFTAG_BITSPERSAMPLE, &p.bits);
  TIFFGetFieldDefaulted(tiff, TIFFTAG_SAMPLEFORMAT, &p.format);
  TIFFGetFieldDefaulted(tiff, TIFFTAG_SAMPLESPERPIXEL, &p.samples);
  TIFFGetFieldDefaulted(tiff, TIFFTAG_COMPRESSION, &p.compression);
  TIFFGetFieldDefaulted(tiff, TIFFTAG_PLANARCONFIG, &p.planar);
  p.tiled = TIFFIsTiled(tiff) != 0;
  return p;
}

std::string layout_text(const PageLayout& p) {
  std::ostringstream s;
  s << p.width << "×" << p.height << ", " << p.bits << "-bit "
    << (p.format == SAMPLEFORMAT_IEEEFP ? "float"
        : p.format == SAMPLEFORMAT_INT  ? "signed"
                                        : "unsigned")
    << ", " << p.samples << " sample(s) per pixel";
  return s.str();
}

VoxelType voxel_type_of(const fs::path& path, const PageLayout& p, const TiffMessages& m) {
  if (p.samples != 1) {
    fail(path,
         "has " + std::to_string(p.samples) +
             " samples per pixel; expected a single-channel (grey) image",
         m);
  }
  if (p.format == SAMPLEFORMAT_UINT && p.bits == 8)
    return VoxelType::uint8;
  if (p.format == SAMPLEFORMAT_UINT && p.bits == 16)
    return VoxelType::uint16;
  if (p.format == SAMPLEFORMAT_UINT && p.bits == 32)
    return VoxelType::uint32;
  if (p.format == SAMPLEFORMAT_IEEEFP && p.bits == 32)
    return VoxelType::float32;
  fail(path,
       "has pixels of type " + layout_text(p) +
           "; expected 8-, 16- or 32-bit unsigned integers or 32-bit floats",
       m);
}

void check_codec(const fs::path& path, const PageLayout& p, const TiffMessages& m) {
  if (TIFFIsCODECConfigured(p.compression) == 0) {
    fail(path,
         "uses TIFF compression " + std::to_string(p.compression) +
             ", which this libtiff cannot decode; expected none, LZW, Deflate or PackBits",
         m);
  }
}

// Length unit names → metres.
std::optional<double> unit_in_metres(std::string unit) {
  std::transform(unit.begin(), unit.end(), unit.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  if (unit == "m")
    return 1.0;
  if (unit == "cm")
    return 1e-2;
  if (unit == "mm")
    return 1e-3;
  if (unit == "um" || unit == "micron" || unit == "microns" || unit == "\xc2\xb5m" ||
      unit == "\xce\xbcm" || unit == "\\u00b5m")
    return 1e-6;
  if (unit == "nm")
    return 1e-9;
  return std::nullopt;
}

// ImageJ: "ImageJ=…\nunit=mm\nspacing=0.07\n" with XResolution/YResolution in pixels per unit.
std::optional<Vec3> imagej_spacing(TIFF* tiff, const std::string& description) {
  if (description.rfind("ImageJ=", 0) != 0)
    return std::nullopt;
  std::map<std::string, std::string> keys;
  std::istringstream lines(description);
  for (std::string line; std::getline(lines, line);) {
    const auto eq = line.find('=');
    if (eq != std::string::npos)
      keys[line.substr(0, eq)] = line.substr(eq + 1);
  }
  const auto unit = keys.count("unit") ? unit_in_metres(keys["unit"]) : std::nullopt;
  float xres = 0, yres = 0;
  if (!unit || TIFFGetField(tiff, TIFFTAG_XRESOLUTION, &xres) == 0 || xres <= 0)
    return std::nullopt;
  if (TIFFGetField(tiff, TIFFTAG_YRESOLUTION, &yres) == 0 || yres <= 0)
    yres = xres;
  const double x = *unit / double(xres), y = *unit / double(yres);
  const double z = keys.count("spacing") ? std::stod(keys["spacing"]) * *unit : x;
  return Vec3{x, y, z};
}

// OME-XML: <Pixels PhysicalSizeX="0.07" PhysicalSizeXUnit="mm" …>; the default unit is µm.
std::optional<Vec3> ome_spacing(const std::string& description) {
  if (description.find("<OME") == std::string::npos)
    return std::nullopt;
  Vec3 spacing{};
  const char* axes[] = {"X", "Y", "Z"};
  for (int d = 0; d < 3; ++d) {
    const std::regex value(std::string("PhysicalSize") + axes[d] + "=\"([0-9.eE+-]+)\"");
    const std::regex unit(std::string("PhysicalSize") + axes[d] + "Unit=\"([^\"]+)\"");
    std::smatch m;
    if (!std::regex_search(description, m, value))
      return std::nullopt;
    double v = std::stod(m[1].str());
    std::smatch u;
    const auto scale = std::regex_search(description, u, unit) ? unit_in_metres(u[1].str()) : 1e-6;
    if (!scale)
      return std::nullopt;
    spacing[d] = v * *scale;
  }
  return spacing;
}

void read_spacing_metadata(TIFF* tiff, VolumeInfo& info) {
  char* text = nullptr;
  if (TIFFGetField(tiff, TIFFTAG_IMAGEDESCRIPTION, &text) == 0 || text == nullptr)
    return;
  const std::string description(text);
  try {
    if (auto s = imagej_spacing(tiff, description)) {
      info.spacing = s;
      info.spacing_source = "ImageJ";
    } else if (auto o = ome_spacing(description)) {
      info.spacing = o;
      info.spacing_source = "OME";
    }
  } catch (const std::exception&) {
    // A malformed number in the description: treat the voxel size as unknown.
  }
  if (info.spacing) {
    for (double v : *info.spacing) {
      if (!(v > 0) || !std::isfinite(v)) {
        info.spacing.reset();
        info.spacing_source.clear();
      }
    }
  }
}

// Reads the current page of `tiff` into `out` (height rows of width voxels).
void read_page(TIFF* tiff, const PageLayout& p, std::span<std::byte> out, const fs::path& path,
               const std::string& page_name, const TiffMessages& m) {
  const std::size_t voxel = p.bits / 8;
  const std::size_t row_bytes = std::size_t{p.width} * voxel;
  if (!p.tiled) {
    const tstrip_t strips = TIFFNumberOfStrips(tiff);
    std::uint32_t rows_per_strip = p.height;
    TIFFGetFieldDefaulted(tiff, TIFFTAG_ROWSPERSTRIP, &rows_per_strip);
    for (tstrip_t s = 0; s < strips; ++s) {
      const std::size_t first_row = std::size_t{s} * rows_per_strip;
      if (first_row >= p.height)
        break;
      const std::size_t rows = std::min<std::size_t>(rows_per_strip, p.height - first_row);
      const tmsize_t got = TIFFReadEncodedStrip(tiff, s, out.data() + first_row * row_bytes,
                                                static_cast<tmsize_t>(rows * row_bytes));
      if (got < 0 || static_cast<std::size_t>(got) < rows * row_bytes) {
        fail(path,
             page_name + ": strip " + std::to_string(s) +
                 " cannot be read (file truncated or damaged)",
             m);
      }
    }
    return;
  }
  std::uint32_t tile_w = 0, tile_h = 0;
  TIFFGetField(tiff, TIFFTAG_TILEWIDTH, &tile_w);
  TIFFGetField(tiff, TIFFTAG_TILELENGTH, &tile_h);
  std::vector<std::byte> tile(static_cast<std::size_t>(TIFFTileSize(tiff)));
  for (std::uint32_t y = 0; y < p.height; y += tile_h) {
    for (std::uint32_t x = 0; x < p.width; x += tile_w) {
      if (TIFFReadTile(tiff, tile.data(), x, y, 0, 0) < 0) {
        fail(path,
             page_name + ": tile at (" + std::to_string(x) + ", " + std::to_string(y) +
                 ") cannot be read (file truncated or damaged)",
             m);
      }
      const std::uint32_t w = std::min(tile_w, p.width - x), h = std::min(tile_h, p.height - y);
      for (std::uint32_t r = 0; r < h; ++r) {
        std::memcpy(out.data() + (std::size_t{y + r} * p.width + x) * voxel,
                    tile.data() + std::size_t{r} * tile_w * voxel, std::size_t{w} * voxel);
      }
    }
  }
}

class TiffStackReader : public VolumeReader {
 public:
  explicit TiffStackReader(const fs::path& path) : path_(path) {
    tiff_ = open_tiff(path, "rm", messages_);
    if (!tiff_)
      fail(path, "is not a readable TIFF file", messages_);
    layout_ = read_layout(tiff_.get());
    info_.path = path;
    info_.format = VolumeFormat::tiff_stack;
    info_.big_tiff = TIFFIsBigTIFF(tiff_.get()) != 0;
    info_.type = voxel_type_of(path, layout_, messages_);
    check_codec(path, layout_, messages_);
    read_spacing_metadata(tiff_.get(), info_);
    // Every page must match the first.
    std::int64_t pages = 1;
    while (TIFFReadDirectory(tiff_.get()) == 1) {
      const PageLayout page = read_layout(tiff_.get());
      if (!(page == layout_)) {
        fail(path,
             "page " + std::to_string(pages) + " is " + layout_text(page) + " but page 0 is " +
                 layout_text(layout_) + "; all pages must match",
             messages_);
      }
      ++pages;
    }
    if (!messages_.last_error.empty()) {
      fail(path,
           "its page directory is damaged after page " + std::to_string(pages - 1) +
               " (file truncated?)",
           messages_);
    }
    info_.dims = {layout_.width, layout_.height, pages};
    checked_volume_bytes(path, info_.dims, info_.type);
    current_ = pages - 1;
  }

  void read_slice(std::int64_t z, std::span<std::byte> out) override {
    if (z < 0 || z >= info_.dims[2] || out.size() != info_.slice_bytes()) {
      throw FileError("'" + path_.string() + "': slice " + std::to_string(z) + " requested of " +
                      std::to_string(info_.dims[2]));
    }
    if (z == current_ + 1) {
      if (TIFFReadDirectory(tiff_.get()) != 1)
        fail(path_, "cannot read page " + std::to_string(z), messages_);
    } else if (z != current_) {
      if (TIFFSetDirectory(tiff_.get(), static_cast<tdir_t>(z)) != 1) {
        fail(path_, "cannot read page " + std::to_string(z), messages_);
      }
    }
    current_ = z;
    read_page(tiff_.get(), layout_, out, path_, "page " + std::to_string(z), messages_);
  }

 private:
  fs::path path_;
  TiffMessages messages_;
  TiffHandle tiff_;
  PageLayout layout_;
  std::int64_t current_ = 0;
};

class TiffSlicesReader : public VolumeReader {
 public:
  explicit TiffSlicesReader(const fs::path& folder) : folder_(folder) {
    // Files NAME<number>.tif(f) with one common NAME; numbers must be consecutive.
    static const std::regex numbered(R"((.*?)(\d+)\.tiff?)", std::regex::icase);
    std::map<std::int64_t, fs::path> by_number;
    std::string prefix;
    bool first = true;
    for (const auto& entry : fs::directory_iterator(folder)) {
      if (!entry.is_regular_file())
        continue;
      const std::string name = entry.path().filename().string();
      std::smatch m;
      if (!std::regex_match(name, m, numbered))
        continue;
      if (first) {
        prefix = m[1].str();
        first = false;
      } else if (m[1].str() != prefix) {
        throw FileError("'" + folder.string() + "': slices with different names ('" + prefix +
                        "…' and '" + m[1].str() + "…'); expected one numbered series");
      }
      if (m[2].length() > 12)
        throw FileError("'" + folder.string() + "': slice '" + name +
                        "' has a number of more than 12 digits; expected slices numbered "
                        "0, 1, 2, … (or from any start)");
      by_number[std::stoll(m[2].str())] = entry.path();
    }
    if (by_number.empty()) {
      throw FileError("'" + folder.string() + "': no numbered .tif slices in this folder");
    }
    std::int64_t expected = by_number.begin()->first;
    for (const auto& [number, path] : by_number) {
      if (number != expected) {
        throw FileError("'" + folder.string() + "': slice numbering has a gap: " +
                        std::to_string(expected) + " is missing (found " +
                        std::to_string(expected - 1) + ", then " + std::to_string(number) + ")");
      }
      files_.push_back(path);
      ++expected;
    }
    TiffMessages m;
    auto tiff = open_tiff(files_[0], "rm", m);
    if (!tiff)
      fail(files_[0], "is not a readable TIFF file", m);
    layout_ = read_layout(tiff.get());
    refuse_stack(tiff.get(), folder, files_[0]);
    info_.path = folder;
    info_.format = VolumeFormat::tiff_slices;
    info_.type = voxel_type_of(files_[0], layout_, m);
    check_codec(files_[0], layout_, m);
    read_spacing_metadata(tiff.get(), info_);
    info_.dims = {layout_.width, layout_.height, static_cast<std::int64_t>(files_.size())};
    checked_volume_bytes(folder, info_.dims, info_.type);
  }

  void read_slice(std::int64_t z, std::span<std::byte> out) override {
    if (z < 0 || z >= info_.dims[2] || out.size() != info_.slice_bytes()) {
      throw FileError("'" + folder_.string() + "': slice " + std::to_string(z) + " requested of " +
                      std::to_string(info_.dims[2]));
    }
    const fs::path& file = files_[static_cast<std::size_t>(z)];
    TiffMessages m;
    auto tiff = open_tiff(file, "rm", m);
    if (!tiff)
      fail(file, "is not a readable TIFF file", m);
    const PageLayout page = read_layout(tiff.get());
    if (!(page == layout_)) {
      fail(file,
           "is " + layout_text(page) + " but the first slice is " + layout_text(layout_) +
               "; all slices must match",
           m);
    }
    read_page(tiff.get(), layout_, out, file, "slice", m);
    refuse_stack(tiff.get(), folder_, file);
  }

 private:
  /// A folder of 3D stacks read as slices would take page 0 of each, silently.
  static void refuse_stack(TIFF* tiff, const fs::path& folder, const fs::path& file) {
    if (TIFFReadDirectory(tiff) == 1)
      throw FileError("'" + folder.string() + "': '" + file.filename().string() +
                      "' holds more than one page (a 3D stack), not a 2D slice; expected a "
                      "folder of 2D slices, or give one stack itself as the scan");
  }

  fs::path folder_;
  std::vector<fs::path> files_;
  PageLayout layout_;
};

void set_page_fields(TIFF* tiff, const VolumeInfo& g, std::int64_t z) {
  const std::uint16_t bits = static_cast<std::uint16_t>(voxel_bytes(g.type) * 8);
  TIFFSetField(tiff, TIFFTAG_IMAGEWIDTH, static_cast<std::uint32_t>(g.dims[0]));
  TIFFSetField(tiff, TIFFTAG_IMAGELENGTH, static_cast<std::uint32_t>(g.dims[1]));
  TIFFSetField(tiff, TIFFTAG_BITSPERSAMPLE, bits);
  TIFFSetField(tiff, TIFFTAG_SAMPLESPERPIXEL, std::uint16_t{1});
  TIFFSetField(tiff, TIFFTAG_SAMPLEFORMAT,
               g.type == VoxelType::float32 ? SAMPLEFORMAT_IEEEFP : SAMPLEFORMAT_UINT);
  TIFFSetField(tiff, TIFFTAG_PHOTOMETRIC, PHOTOMETRIC_MINISBLACK);
  TIFFSetField(tiff, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG);
  TIFFSetField(tiff, TIFFTAG_COMPRESSION, COMPRESSION_NONE);
  const std::size_t row_bytes = static_cast<std::size_t>(g.dims[0]) * bits / 8;
  const auto rows = static_cast<std::uint32_t>(std::max<std::size_t>(1, (256 * 1024) / row_bytes));
  TIFFSetField(tiff, TIFFTAG_ROWSPERSTRIP, rows);
  // Pixels per mm in X/YResolution for simple viewers; the full voxel size in an OME-XML
  // description (Fiji/Bio-Formats, tifffile and Burrow read it). Not ImageJ's own
  // description: readers of that format assume all pages' data is contiguous, which
  // libtiff (a directory after each page) does not guarantee.
  TIFFSetField(tiff, TIFFTAG_RESOLUTIONUNIT, RESUNIT_NONE);
  TIFFSetField(tiff, TIFFTAG_XRESOLUTION, static_cast<float>(1e-3 / (*g.spacing)[0]));
  TIFFSetField(tiff, TIFFTAG_YRESOLUTION, static_cast<float>(1e-3 / (*g.spacing)[1]));
  if (z == 0) {
    const char* type = g.type == VoxelType::uint8    ? "uint8"
                       : g.type == VoxelType::uint16 ? "uint16"
                       : g.type == VoxelType::uint32 ? "uint32"
                                                     : "float";
    std::ostringstream d;
    d.precision(12);
    d << R"(<?xml version="1.0" encoding="UTF-8"?>)"
      << R"(<OME xmlns="http://www.openmicroscopy.org/Schemas/OME/2016-06" Creator="Burrow">)"
      << R"(<Image ID="Image:0" Name="volume"><Pixels ID="Pixels:0" DimensionOrder="XYZCT" Type=")"
      << type << R"(" SizeX=")" << g.dims[0] << R"(" SizeY=")" << g.dims[1] << R"(" SizeZ=")"
      << g.dims[2] << R"(" SizeC="1" SizeT="1" PhysicalSizeX=")" << (*g.spacing)[0] * 1e3
      << R"(" PhysicalSizeXUnit="mm" PhysicalSizeY=")" << (*g.spacing)[1] * 1e3
      << R"(" PhysicalSizeYUnit="mm" PhysicalSizeZ=")" << (*g.spacing)[2] * 1e3
      << R"(" PhysicalSizeZUnit="mm"><Channel ID="Channel:0:0" SamplesPerPixel="1"/>)"
      << R"(<TiffData IFD="0" PlaneCount=")" << g.dims[2] << R"("/></Pixels></Image></OME>)";
    TIFFSetField(tiff, TIFFTAG_IMAGEDESCRIPTION, d.str().c_str());
  }
  TIFFSetField(tiff, TIFFTAG_SOFTWARE, "Burrow");
}

void write_page(TIFF* tiff, const VolumeInfo& g, std::span<const std::byte> slice,
                const fs::path& path, const TiffMessages& m) {
  const std::size_t row_bytes = static_cast<std::size_t>(g.dims[0]) * voxel_bytes(g.type);
  std::uint32_t rows = 1;
  TIFFGetField(tiff, TIFFTAG_ROWSPERSTRIP, &rows);
  for (std::uint32_t y = 0, s = 0; y < g.dims[1]; y += rows, ++s) {
    const std::size_t n = std::min<std::size_t>(rows, static_cast<std::size_t>(g.dims[1] - y));
    // libtiff's API takes a non-const buffer for writing but does not modify it.
    void* data = const_cast<std::byte*>(slice.data() + std::size_t{y} * row_bytes);
    if (TIFFWriteEncodedStrip(tiff, s, data, static_cast<tmsize_t>(n * row_bytes)) < 0) {
      fail(path, "cannot write (disk full?)", m);
    }
  }
  if (TIFFWriteDirectory(tiff) != 1)
    fail(path, "cannot write (disk full?)", m);
}

class TiffStackWriter : public VolumeWriter {
 public:
  TiffStackWriter(const fs::path& path, const VolumeInfo& g, bool big_tiff)
      : replacement_(path), geometry_(g) {
    tiff_ = open_tiff(replacement_.temporary(), big_tiff ? "w8" : "w", messages_);
    if (!tiff_)
      fail(path, "cannot be created", messages_);
  }
  void write_slice(std::span<const std::byte> slice) override {
    set_page_fields(tiff_.get(), geometry_, z_);
    write_page(tiff_.get(), geometry_, slice, replacement_.target(), messages_);
    ++z_;
  }
  void finish() override {
    if (z_ != geometry_.dims[2]) {
      throw FileError("'" + replacement_.target().string() + "': " + std::to_string(z_) +
                      " slices written, " + std::to_string(geometry_.dims[2]) + " expected");
    }
    TIFF* raw = tiff_.release();
    TIFFClose(raw);
    if (!messages_.last_error.empty())
      fail(replacement_.target(), "cannot be written", messages_);
    replacement_.commit();
  }

 private:
  AtomicReplacement replacement_;
  VolumeInfo geometry_;
  TiffMessages messages_;
  TiffHandle tiff_;
  std::int64_t z_ = 0;
};

class TiffSlicesWriter : public VolumeWriter {
 public:
  TiffSlicesWriter(const fs::path& folder, const VolumeInfo& g) : folder_(folder), geometry_(g) {
    std::error_code ec;
    if (fs::exists(folder, ec) && !fs::is_empty(folder, ec)) {
      throw FileError("'" + folder.string() +
                      "': folder exists and is not empty; slices are written "
                      "into a new or empty folder");
    }
    temporary_ = folder.parent_path() /
                 ("." + folder.filename().string() + ".tmp-" + std::to_string(::getpid()));
    fs::remove_all(temporary_, ec);
    fs::create_directories(temporary_, ec);
    if (ec)
      throw FileError("'" + folder.string() + "': cannot create folder: " + ec.message());
    digits_ = std::max<int>(4, static_cast<int>(std::to_string(g.dims[2] - 1).size()));
  }
  ~TiffSlicesWriter() override {
    if (!finished_) {
      std::error_code ec;
      fs::remove_all(temporary_, ec);
    }
  }
  void write_slice(std::span<const std::byte> slice) override {
    char name[64];
    std::snprintf(name, sizeof name, "slice-%0*lld.tif", digits_, static_cast<long long>(z_));
    TiffMessages m;
    const fs::path file = temporary_ / name;
    auto tiff = open_tiff(file, "w", m);
    if (!tiff)
      fail(file, "cannot be created", m);
    VolumeInfo single = geometry_;
    set_page_fields(tiff.get(), single, 0);
    write_page(tiff.get(), geometry_, slice, file, m);
    ++z_;
  }
  void finish() override {
    if (z_ != geometry_.dims[2]) {
      throw FileError("'" + folder_.string() + "': " + std::to_string(z_) + " slices written, " +
                      std::to_string(geometry_.dims[2]) + " expected");
    }
    std::error_code ec;
    fs::remove(folder_, ec);  // an empty folder may stand in the way of the rename
    fs::rename(temporary_, folder_, ec);
    if (ec)
      throw FileError("'" + folder_.string() + "': cannot move slices into place: " + ec.message());
    finished_ = true;
  }

 private:
  fs::path folder_, temporary_;
  VolumeInfo geometry_;
  int digits_ = 4;
  std::int64_t z_ = 0;
  bool finished_ = false;
};

}  // namespace

std::unique_ptr<VolumeReader> open_tiff_stack(const fs::path& path) {
  return std::make_unique<TiffStackReader>(path);
}
std::unique_ptr<VolumeReader> open_tiff_slices(const fs::path& folder) {
  return std::make_unique<TiffSlicesReader>(folder);
}
std::unique_ptr<VolumeWriter> create_tiff_stack(const fs::path& path, const VolumeInfo& g,
                                                bool big_tiff) {
  return std::make_unique<TiffStackWriter>(path, g, big_tiff);
}
std::unique_ptr<VolumeWriter> create_tiff_slices(const fs::path& folder, const VolumeInfo& g) {
  return std::make_unique<TiffSlicesWriter>(folder, g);
}

}  // namespace burrow::io::detail
