#include "burrow/io/project_file.h"
#include "burrow/tunnel/straight_segments.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>

#include "burrow/error.h"
#include "burrow/io/atomic_file.h"
#include "burrow/io/file_guard.h"
#include "burrow/io/volume_io.h"
#include "burrow/params/parameters_io.h"
#include "burrow/version.h"
#include "hdf5_file.h"
#include "parallel.h"
#include "project_groups.h"
#include "project_seal.h"

namespace burrow::io {

namespace {

using h5::Context;
using h5::Handle;

std::string numbered(std::size_t i) {
  char text[24];
  std::snprintf(text, sizeof text, "%04zu", i);
  return text;
}

std::vector<double> to_vector(const Vec3& v) {
  return {v[0], v[1], v[2]};
}
std::vector<double> to_vector(const Quat& q) {
  return {q[0], q[1], q[2], q[3]};
}
Vec3 to_vec3(const std::vector<double>& v) {
  return {v[0], v[1], v[2]};
}
Quat to_quat(const std::vector<double>& v) {
  return {v[0], v[1], v[2], v[3]};
}

// ---------------------------------------------------------------------------- writing

}  // namespace

void write_container(const Context& ctx, hid_t file, const Container& c) {
  Handle g = h5::create_group(ctx, file, "container");
  h5::write_attribute(ctx, g.get(), "axis_center_m", to_vector(c.axis_center));
  h5::write_attribute(ctx, g.get(), "bottom_radius_m", c.bottom_radius);
  h5::write_attribute(ctx, g.get(), "top_radius_m", c.top_radius);
  h5::write_attribute(ctx, g.get(), "height_m", c.height);
}

namespace {

void write_porosity(const Context& ctx, hid_t file, const PorosityField& f) {
  if (!f.measured())
    return;
  Handle g = h5::create_group(ctx, file, "porosity");
  h5::write_attribute(ctx, g.get(), "window_m", f.window);
  h5::write_attribute(ctx, g.get(), "origin_m", to_vector(f.origin));
  h5::write_attribute(ctx, g.get(), "step_m", to_vector(f.step));
  h5::write_attribute(ctx, g.get(), "dims",
                      std::vector<double>{double(f.dims[0]), double(f.dims[1]), double(f.dims[2])});
  h5::write_attribute(ctx, g.get(), "bulk", f.bulk);
  h5::write_attribute(ctx, g.get(), "sand_top_z_m", f.sand_top_z);
  h5::write(ctx, g.get(), "porosity", f.porosity);
}

PorosityField read_porosity(const Context& ctx, hid_t file) {
  PorosityField f;
  auto g = h5::open_group(ctx, file, "porosity");
  if (!g)
    return f;
  f.window = h5::read_double_attribute(ctx, g->get(), "window_m");
  f.origin = to_vec3(h5::read_doubles_attribute(ctx, g->get(), "origin_m", 3));
  f.step = to_vec3(h5::read_doubles_attribute(ctx, g->get(), "step_m", 3));
  const std::vector<double> dims = h5::read_doubles_attribute(ctx, g->get(), "dims", 3);
  for (int a = 0; a < 3; ++a) {
    if (!(dims[a] >= 0 && dims[a] < 1e9 && dims[a] == std::floor(dims[a])))
      ctx.fail("/porosity: dims " + std::to_string(dims[a]) + "; expected a whole count");
    f.dims[a] = static_cast<std::int64_t>(dims[a]);
  }
  f.bulk = h5::read_double_attribute(ctx, g->get(), "bulk");
  f.sand_top_z = h5::read_double_attribute(ctx, g->get(), "sand_top_z_m");
  f.porosity = h5::read<float>(ctx, g->get(), "porosity");
  // The product in double: three dims below 1e9 can overflow 64-bit integers.
  if (!(f.window > 0) || !(f.step[0] > 0 && f.step[1] > 0 && f.step[2] > 0) ||
      double(f.porosity.size()) != double(f.dims[0]) * double(f.dims[1]) * double(f.dims[2]))
    ctx.fail("/porosity: " + std::to_string(f.porosity.size()) + " windows for dims " +
             std::to_string(f.dims[0]) + " x " + std::to_string(f.dims[1]) + " x " +
             std::to_string(f.dims[2]) + " and window " + std::to_string(f.window) +
             " m; expected as many windows as dims give and positive window sizes");
  return f;
}

void write_scans(const Context& ctx, hid_t file, const std::vector<Scan>& scans) {
  Handle group = h5::create_group(ctx, file, "scans");
  for (std::size_t i = 0; i < scans.size(); ++i) {
    const Scan& s = scans[i];
    Handle g = h5::create_group(ctx, group.get(), numbered(i));
    h5::write_attribute(ctx, g.get(), "name", s.name);
    h5::write_attribute(ctx, g.get(), "role",
                        std::string(s.role == ScanRole::reference ? "reference" : "frame"));
    h5::write_attribute(ctx, g.get(), "frame_index", std::int64_t{s.frame_index});
    h5::write_attribute(ctx, g.get(), "time_minutes", s.time_minutes);
    const Volume& v = s.volume;
    h5::write_attribute(
        ctx, g.get(), "dims",
        std::vector<double>{double(v.dims[0]), double(v.dims[1]), double(v.dims[2])});
    h5::write_attribute(ctx, g.get(), "spacing_m", to_vector(v.spacing));
    h5::write_attribute(ctx, g.get(), "origin_m", to_vector(v.origin));
    h5::write_attribute(ctx, g.get(), "voxel_type", std::string(voxel_type_name(v.type)));
    h5::write_attribute(ctx, g.get(), "source_path", v.source_path);
    h5::write_attribute(ctx, g.get(), "source_checksum", v.source_checksum);
    h5::write_attribute(ctx, g.get(), "to_reference_rotation", to_vector(s.to_reference.rotation));
    h5::write_attribute(ctx, g.get(), "to_reference_translation_m",
                        to_vector(s.to_reference.translation));
    h5::write_attribute(ctx, g.get(), "registration_residual_voxels",
                        s.registration_residual_voxels);
    if (v.in_memory()) {
      // Stored as raw bytes of the voxel type, x fastest; dims say the shape.
      h5::write_raw(ctx, g.get(), "voxels", H5T_NATIVE_UINT8, v.voxels.data(), v.voxels.size(), 1);
    }
  }
}

}  // namespace

void write_grains(const Context& ctx, hid_t file, const GrainTable& t) {
  Handle g = h5::create_group(ctx, file, "grains");
  h5::write(ctx, g.get(), "id", t.id);
  h5::write(ctx, g.get(), "voxel_count", t.voxel_count);
  h5::write(ctx, g.get(), "volume_m3", t.volume);
  h5::write(ctx, g.get(), "centroid_m", t.centroid);
  h5::write(ctx, g.get(), "principal_inertia_kg_m2", t.principal_inertia);
  h5::write(ctx, g.get(), "orientation", t.orientation);
  h5::write(ctx, g.get(), "radius_m", t.radius);
  h5::write(ctx, g.get(), "equivalent_radius_m", t.equivalent_radius);
  h5::write(ctx, g.get(), "bounding_box_voxels", t.bounding_box);
  h5::write(ctx, g.get(), "flags", t.flags);
  h5::write(ctx, g.get(), "surface_area_m2", t.surface_area);
  h5::write(ctx, g.get(), "sphericity", t.sphericity);
  h5::write(ctx, g.get(), "coordination", t.coordination);
}

namespace {

constexpr double phi_quanta_per_cell = 512;

void write_avatars(const Context& ctx, hid_t file, const AvatarSet& a) {
  Handle g = h5::create_group(ctx, file, "avatars");
  h5::write(ctx, g.get(), "grain_id", a.grain_id);
  h5::write(ctx, g.get(), "grid_dims", a.grid_dims);
  h5::write(ctx, g.get(), "grid_spacing_m", a.grid_spacing);
  h5::write(ctx, g.get(), "grid_origin_m", a.grid_origin);
  h5::write(ctx, g.get(), "phi_offset", a.phi_offset);
  {
    // φ as int16 in units of 1/512 of each avatar's cell: half the bytes of float32, exact
    // to 1/1024 cell, and ±64 cells of range (farther samples are clamped; contacts only
    // look within a cell or two of the surface).
    LargeVector<std::int16_t> quantised(a.phi.size());
    parallel::for_each(std::size_t{0}, a.size(), [&](std::size_t i) {
      const auto per_metre = static_cast<float>(phi_quanta_per_cell / a.grid_spacing[i]);
      const float* phi = a.phi.data();
      std::int16_t* out = quantised.data();
      for (std::uint64_t s = a.phi_offset[i]; s < a.phi_offset[i + 1]; ++s) {
        // Round half away from zero by hand: std::nearbyint is a libm call here.
        const float q = std::clamp(phi[s] * per_metre, -32767.0f, 32767.0f);
        out[s] = static_cast<std::int16_t>(q >= 0 ? q + 0.5f : q - 0.5f);
      }
    });
    h5::write(ctx, g.get(), "phi_q", quantised);
    Handle d(H5Dopen2(g.get(), "phi_q", H5P_DEFAULT), H5Dclose);
    h5::write_attribute(ctx, d.get(), "quanta_per_cell", phi_quanta_per_cell);
  }
  h5::write(ctx, g.get(), "node_offset", a.node_offset);
  h5::write(ctx, g.get(), "nodes_m", a.nodes);
  h5::write(ctx, g.get(), "mass_kg", a.mass);
  h5::write(ctx, g.get(), "center_of_mass_m", a.center_of_mass);
  h5::write(ctx, g.get(), "principal_inertia_kg_m2", a.principal_inertia);
  h5::write(ctx, g.get(), "orientation", a.orientation);
  h5::write(ctx, g.get(), "bounding_radius_m", a.bounding_radius);
}

void write_contacts(const Context& ctx, hid_t file, const ContactList& c) {
  Handle g = h5::create_group(ctx, file, "contacts");
  h5::write(ctx, g.get(), "pairs", c.pairs);
  h5::write(ctx, g.get(), "area_m2", c.area);
}

void write_excavation(const Context& ctx, hid_t file, const Excavation& e) {
  Handle g = h5::create_group(ctx, file, "excavation");
  h5::write(ctx, g.get(), "frame_indices", e.frame_indices);
  h5::write(ctx, g.get(), "frame_times_minutes", e.frame_times_minutes);
  h5::write(ctx, g.get(), "removal_frame", e.removal_frame);
  h5::write(ctx, g.get(), "moved", e.moved);
}

void write_tunnels(const Context& ctx, hid_t file, const std::vector<Tunnel>& tunnels) {
  Handle group = h5::create_group(ctx, file, "tunnels");
  for (std::size_t i = 0; i < tunnels.size(); ++i) {
    const Tunnel& t = tunnels[i];
    Handle g = h5::create_group(ctx, group.get(), numbered(i));
    h5::write_attribute(ctx, g.get(), "id", std::int64_t{t.id});
    h5::write_attribute(ctx, g.get(), "locked", std::int64_t{t.locked ? 1 : 0});
    h5::write(ctx, g.get(), "knots_m", t.knots);
    std::vector<double> s(t.samples.size()), angle(s.size()), radius(s.size()), aspect(s.size()),
        moment(s.size()), wall(s.size());
    std::vector<std::uint32_t> surface(s.size());
    std::vector<Vec3> position(s.size()), tangent(s.size());
    for (std::size_t k = 0; k < s.size(); ++k) {
      const TunnelSample& p = t.samples[k];
      s[k] = p.arc_length;
      position[k] = p.position;
      tangent[k] = p.tangent;
      angle[k] = p.digging_angle;
      radius[k] = p.radius;
      aspect[k] = p.aspect_ratio;
      moment[k] = p.moment_radius;
      wall[k] = p.wall_radius;
      surface[k] = p.surface_grain_count;
    }
    h5::write(ctx, g.get(), "arc_length_m", s);
    h5::write(ctx, g.get(), "position_m", position);
    h5::write(ctx, g.get(), "tangent", tangent);
    h5::write(ctx, g.get(), "digging_angle_rad", angle);
    h5::write(ctx, g.get(), "radius_m", radius);
    h5::write(ctx, g.get(), "aspect_ratio", aspect);
    h5::write(ctx, g.get(), "moment_radius_m", moment);
    h5::write(ctx, g.get(), "wall_radius_m", wall);
    h5::write(ctx, g.get(), "surface_grain_count", surface);
    h5::write(ctx, g.get(), "surface_grains", t.surface_grains);
    h5::write(ctx, g.get(), "surface_offsets", t.surface_offsets);
  }
}

void write_simulation(const Context& ctx, hid_t file, const std::vector<SimulationFrame>& frames) {
  Handle sim = h5::create_group(ctx, file, "simulation");
  Handle group = h5::create_group(ctx, sim.get(), "frames");
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const SimulationFrame& f = frames[i];
    Handle g = h5::create_group(ctx, group.get(), numbered(i));
    h5::write_attribute(ctx, g.get(), "frame_index", std::int64_t{f.frame_index});
    h5::write_attribute(ctx, g.get(), "kinetic_energy_J", f.kinetic_energy);
    h5::write_attribute(ctx, g.get(), "unbalanced_force_ratio", f.unbalanced_force_ratio);
    h5::write_attribute(ctx, g.get(), "steps", f.steps);
    h5::write_attribute(ctx, g.get(), "time_step_s", f.time_step);
    h5::write(ctx, g.get(), "grain_rows", f.grain_rows);
    h5::write(ctx, g.get(), "position_m", f.position);
    h5::write(ctx, g.get(), "orientation", f.orientation);
    h5::write(ctx, g.get(), "velocity_m_per_s", f.velocity);
    h5::write(ctx, g.get(), "angular_velocity_rad_per_s", f.angular_velocity);
    const std::size_t nc = f.contacts.size();
    std::vector<std::array<std::uint32_t, 2>> pairs(nc);
    std::vector<Vec3> force(nc), branch(nc), point(nc);
    for (std::size_t c = 0; c < nc; ++c) {
      pairs[c] = {f.contacts[c].first, f.contacts[c].second};
      force[c] = f.contacts[c].force;
      branch[c] = f.contacts[c].branch;
      point[c] = f.contacts[c].point;
    }
    h5::write(ctx, g.get(), "contact_pairs", pairs);
    h5::write(ctx, g.get(), "contact_force_N", force);
    h5::write(ctx, g.get(), "contact_branch_m", branch);
    h5::write(ctx, g.get(), "contact_point_m", point);
    const std::size_t nb = f.bonds.size();
    std::vector<std::array<std::uint32_t, 2>> bond_pairs(nb);
    std::vector<std::uint8_t> intact(nb);
    std::vector<Vec3> fn(nb), fs(nb), moment(nb);
    for (std::size_t b = 0; b < nb; ++b) {
      bond_pairs[b] = {f.bonds[b].first, f.bonds[b].second};
      intact[b] = f.bonds[b].intact ? 1 : 0;
      fn[b] = f.bonds[b].normal_force;
      fs[b] = f.bonds[b].shear_force;
      moment[b] = f.bonds[b].moment;
    }
    h5::write(ctx, g.get(), "bond_pairs", bond_pairs);
    h5::write(ctx, g.get(), "bond_intact", intact);
    h5::write(ctx, g.get(), "bond_normal_force_N", fn);
    h5::write(ctx, g.get(), "bond_shear_force_N", fs);
    h5::write(ctx, g.get(), "bond_moment_N_m", moment);
  }
}

void write_provenance(const Context& ctx, hid_t file, const std::vector<Provenance>& records) {
  Handle group = h5::create_group(ctx, file, "provenance");
  for (const Provenance& p : records) {
    Handle g = h5::create_group(ctx, group.get(), p.stage);
    h5::write_attribute(ctx, g.get(), "software_version", p.software_version);
    h5::write_attribute(ctx, g.get(), "created_utc", p.created_utc);
    h5::write_attribute(ctx, g.get(), "parameters_toml", p.parameters_toml);
    std::string inputs;
    for (const auto& input : p.inputs) {
      inputs += input + "\n";
    }
    h5::write_attribute(ctx, g.get(), "inputs", inputs);
  }
}

// ---------------------------------------------------------------------------- reading

enum class Seal : std::uint8_t { check, ignore };

Handle open_project_file(const std::filesystem::path& path, const Context& ctx,
                         Seal seal = Seal::check) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    throw FileError("'" + path.string() + "': no such file");
  }
  if (std::filesystem::is_directory(path, ec)) {
    throw FileError("'" + path.string() + "': is a directory, expected a .burrow project file");
  }
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) {
      throw FileError("'" + path.string() + "': cannot be opened for reading");
    }
  }
  // Before HDF5 parses anything: a damaged file can make it read out of bounds.
  if (seal == Seal::check)
    (void)detail::check_seal(path);
  const htri_t is_hdf5 = H5Fis_hdf5(path.c_str());
  if (is_hdf5 <= 0) {
    H5Eclear2(H5E_DEFAULT);
    throw FileError("'" + path.string() +
                    "': not a Burrow project (not an HDF5 file, or its header is damaged)");
  }
  Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!file.valid()) {
    ctx.fail("cannot open the project (truncated or damaged HDF5 file)");
  }
  if (!h5::has_attribute(file.get(), "format") ||
      h5::read_string_attribute(ctx, file.get(), "format") != project_format_tag) {
    throw FileError("'" + path.string() +
                    "': an HDF5 file but not a Burrow project (no root attribute format = \"" +
                    project_format_tag + "\")");
  }
  const std::int64_t version = h5::read_int_attribute(ctx, file.get(), "schema_version");
  if (version > project_schema_version) {
    const std::string writer = h5::has_attribute(file.get(), "software_version")
                                   ? h5::read_string_attribute(ctx, file.get(), "software_version")
                                   : "unknown";
    throw FileError("'" + path.string() + "': written with project schema " +
                    std::to_string(version) + " by Burrow " + writer + "; this Burrow (" +
                    version_string + ") reads schema " + std::to_string(project_schema_version) +
                    " or older: update Burrow");
  }
  if (version < 1) {
    throw FileError("'" + path.string() + "': invalid project schema version " +
                    std::to_string(version));
  }
  return file;
}

}  // namespace

Container read_container(const Context& ctx, hid_t file) {
  Container c;
  if (auto g = h5::open_group(ctx, file, "container")) {
    c.axis_center = to_vec3(h5::read_doubles_attribute(ctx, g->get(), "axis_center_m", 3));
    c.bottom_radius = h5::read_double_attribute(ctx, g->get(), "bottom_radius_m");
    c.top_radius = h5::read_double_attribute(ctx, g->get(), "top_radius_m");
    c.height = h5::read_double_attribute(ctx, g->get(), "height_m");
  }
  return c;
}

namespace {

std::vector<Scan> read_scans(const Context& ctx, hid_t file) {
  std::vector<Scan> scans;
  auto group = h5::open_group(ctx, file, "scans");
  if (!group) {
    return scans;
  }
  for (const std::string& member : h5::member_names(ctx, group->get())) {
    auto g = h5::open_group(ctx, group->get(), member);
    Scan s;
    s.name = h5::read_string_attribute(ctx, g->get(), "name");
    const std::string role = h5::read_string_attribute(ctx, g->get(), "role");
    if (role != "reference" && role != "frame") {
      ctx.fail("scan '" + member + "' has role '" + role + "', expected reference or frame");
    }
    s.role = role == "reference" ? ScanRole::reference : ScanRole::frame;
    s.frame_index = static_cast<int>(h5::read_int_attribute(ctx, g->get(), "frame_index"));
    s.time_minutes = h5::read_double_attribute(ctx, g->get(), "time_minutes");
    Volume& v = s.volume;
    const auto dims = h5::read_doubles_attribute(ctx, g->get(), "dims", 3);
    v.dims = {std::int64_t(dims[0]), std::int64_t(dims[1]), std::int64_t(dims[2])};
    v.spacing = to_vec3(h5::read_doubles_attribute(ctx, g->get(), "spacing_m", 3));
    v.origin = to_vec3(h5::read_doubles_attribute(ctx, g->get(), "origin_m", 3));
    try {
      v.type = voxel_type_from_name(h5::read_string_attribute(ctx, g->get(), "voxel_type"));
    } catch (const ParameterError& e) {
      ctx.fail("scan '" + member + "': " + e.what());
    }
    v.source_path = h5::read_string_attribute(ctx, g->get(), "source_path");
    v.source_checksum = h5::read_string_attribute(ctx, g->get(), "source_checksum");
    s.to_reference.rotation =
        to_quat(h5::read_doubles_attribute(ctx, g->get(), "to_reference_rotation", 4));
    s.to_reference.translation =
        to_vec3(h5::read_doubles_attribute(ctx, g->get(), "to_reference_translation_m", 3));
    s.registration_residual_voxels =
        h5::read_double_attribute(ctx, g->get(), "registration_residual_voxels");
    if (h5::exists(g->get(), "voxels")) {
      const std::uint64_t bytes = h5::read_shape(ctx, g->get(), "voxels", 1);
      const auto expected = static_cast<std::uint64_t>(v.voxel_count()) * voxel_bytes(v.type);
      if (v.dims[0] <= 0 || v.dims[1] <= 0 || v.dims[2] <= 0 || bytes != expected) {
        ctx.fail("scan '" + member + "' has " + std::to_string(bytes) + " voxel bytes, expected " +
                 std::to_string(expected) + " for its dims");
      }
      v.voxels.resize(bytes);
      h5::read_raw(ctx, g->get(), "voxels", H5T_NATIVE_UINT8, v.voxels.data());
    }
    scans.push_back(std::move(s));
  }
  return scans;
}

}  // namespace

GrainTable read_grains(const Context& ctx, hid_t file) {
  GrainTable t;
  auto g = h5::open_group(ctx, file, "grains");
  if (!g) {
    return t;
  }
  t.id = h5::read<std::uint32_t>(ctx, g->get(), "id");
  t.voxel_count = h5::read<std::int64_t>(ctx, g->get(), "voxel_count");
  t.volume = h5::read<double>(ctx, g->get(), "volume_m3");
  t.centroid = h5::read<Vec3>(ctx, g->get(), "centroid_m");
  t.principal_inertia = h5::read<Vec3>(ctx, g->get(), "principal_inertia_kg_m2");
  t.orientation = h5::read<Quat>(ctx, g->get(), "orientation");
  t.radius = h5::read<double>(ctx, g->get(), "radius_m");
  t.equivalent_radius = h5::read<double>(ctx, g->get(), "equivalent_radius_m");
  t.bounding_box = h5::read<std::array<std::int64_t, 6>>(ctx, g->get(), "bounding_box_voxels");
  t.flags = h5::read<std::uint32_t>(ctx, g->get(), "flags");
  // Columns added after the first files were written: zero when absent.
  auto optional_column = [&]<typename T>(const char* name, std::vector<T>& column) {
    if (h5::exists(g->get(), name))
      column = h5::read<T>(ctx, g->get(), name);
    else
      column.assign(t.id.size(), T{});
  };
  optional_column("surface_area_m2", t.surface_area);
  optional_column("sphericity", t.sphericity);
  optional_column("coordination", t.coordination);
  if (!t.consistent()) {
    ctx.fail("/grains columns have different lengths");
  }
  return t;
}

namespace {

AvatarSet read_avatars(const Context& ctx, hid_t file) {
  AvatarSet a;
  auto g = h5::open_group(ctx, file, "avatars");
  if (!g) {
    return a;
  }
  a.grain_id = h5::read<std::uint32_t>(ctx, g->get(), "grain_id");
  a.grid_dims = h5::read<Index3>(ctx, g->get(), "grid_dims");
  a.grid_spacing = h5::read<double>(ctx, g->get(), "grid_spacing_m");
  a.grid_origin = h5::read<Vec3>(ctx, g->get(), "grid_origin_m");
  a.phi_offset = h5::read<std::uint64_t>(ctx, g->get(), "phi_offset");
  if (h5::exists(g->get(), "phi_q")) {
    const auto quantised =
        h5::read<std::int16_t, LargeVector<std::int16_t>>(ctx, g->get(), "phi_q");
    Handle d(H5Dopen2(g->get(), "phi_q", H5P_DEFAULT), H5Dclose);
    const double quanta = h5::read_double_attribute(ctx, d.get(), "quanta_per_cell");
    if (!(quanta > 0))
      ctx.fail("/avatars/phi_q has quanta_per_cell " + std::to_string(quanta) +
               "; expected a positive number");
    if (a.grid_spacing.size() + 1 != a.phi_offset.size() || a.phi_offset.back() != quantised.size())
      ctx.fail("/avatars/phi_q disagrees with /avatars/phi_offset");
    for (std::size_t i = 0; i + 1 < a.phi_offset.size(); ++i) {
      if (a.phi_offset[i + 1] < a.phi_offset[i])
        ctx.fail("/avatars/phi_offset decreases");
    }
    a.phi.resize(quantised.size());
    parallel::for_each(std::size_t{0}, a.phi_offset.size() - 1, [&](std::size_t i) {
      const auto metres_per_quantum = static_cast<float>(a.grid_spacing[i] / quanta);
      const std::int16_t* in = quantised.data();
      float* phi = a.phi.data();
      for (std::uint64_t s = a.phi_offset[i]; s < a.phi_offset[i + 1]; ++s)
        phi[s] = float(in[s]) * metres_per_quantum;
    });
  } else {
    a.phi = h5::read<float, LargeVector<float>>(ctx, g->get(), "phi_m");  // files before phi_q
  }
  a.node_offset = h5::read<std::uint64_t>(ctx, g->get(), "node_offset");
  a.nodes =
      h5::read<std::array<float, 3>, LargeVector<std::array<float, 3>>>(ctx, g->get(), "nodes_m");
  a.mass = h5::read<double>(ctx, g->get(), "mass_kg");
  a.center_of_mass = h5::read<Vec3>(ctx, g->get(), "center_of_mass_m");
  a.principal_inertia = h5::read<Vec3>(ctx, g->get(), "principal_inertia_kg_m2");
  a.orientation = h5::read<Quat>(ctx, g->get(), "orientation");
  a.bounding_radius = h5::read<double>(ctx, g->get(), "bounding_radius_m");
  if (!a.consistent()) {
    ctx.fail("/avatars arrays or offsets disagree with each other");
  }
  return a;
}

ContactList read_contacts(const Context& ctx, hid_t file) {
  ContactList c;
  auto g = h5::open_group(ctx, file, "contacts");
  if (!g) {
    return c;
  }
  c.pairs = h5::read<std::array<std::uint32_t, 2>>(ctx, g->get(), "pairs");
  c.area = h5::read<double>(ctx, g->get(), "area_m2");
  if (c.pairs.size() != c.area.size()) {
    ctx.fail("/contacts/pairs and /contacts/area_m2 have different lengths");
  }
  return c;
}

Excavation read_excavation(const Context& ctx, hid_t file) {
  Excavation e;
  auto g = h5::open_group(ctx, file, "excavation");
  if (!g) {
    return e;
  }
  e.frame_indices = h5::read<std::int32_t>(ctx, g->get(), "frame_indices");
  e.frame_times_minutes = h5::read<double>(ctx, g->get(), "frame_times_minutes");
  e.removal_frame = h5::read<std::int32_t>(ctx, g->get(), "removal_frame");
  e.moved = h5::read<std::uint8_t>(ctx, g->get(), "moved");
  if (!e.consistent()) {
    ctx.fail("/excavation arrays have inconsistent lengths");
  }
  return e;
}

template <typename T>
void require_rows(const Context& ctx, const std::vector<T>& v, std::size_t rows,
                  const std::string& what) {
  if (v.size() != rows) {
    ctx.fail(what + " has " + std::to_string(v.size()) + " rows, expected " + std::to_string(rows));
  }
}

std::vector<Tunnel> read_tunnels(const Context& ctx, hid_t file) {
  std::vector<Tunnel> tunnels;
  auto group = h5::open_group(ctx, file, "tunnels");
  if (!group) {
    return tunnels;
  }
  for (const std::string& member : h5::member_names(ctx, group->get())) {
    auto g = h5::open_group(ctx, group->get(), member);
    const std::string where = "/tunnels/" + member;
    Tunnel t;
    t.id = static_cast<std::int32_t>(h5::read_int_attribute(ctx, g->get(), "id"));
    t.locked = h5::read_int_attribute(ctx, g->get(), "locked") != 0;
    t.knots = h5::read<Vec3>(ctx, g->get(), "knots_m");
    const auto s = h5::read<double>(ctx, g->get(), "arc_length_m");
    const auto position = h5::read<Vec3>(ctx, g->get(), "position_m");
    const auto tangent = h5::read<Vec3>(ctx, g->get(), "tangent");
    const auto angle = h5::read<double>(ctx, g->get(), "digging_angle_rad");
    const auto radius = h5::read<double>(ctx, g->get(), "radius_m");
    const auto aspect = h5::read<double>(ctx, g->get(), "aspect_ratio");
    require_rows(ctx, position, s.size(), where + "/position_m");
    require_rows(ctx, tangent, s.size(), where + "/tangent");
    require_rows(ctx, angle, s.size(), where + "/digging_angle_rad");
    require_rows(ctx, radius, s.size(), where + "/radius_m");
    require_rows(ctx, aspect, s.size(), where + "/aspect_ratio");
    t.samples.resize(s.size());
    for (std::size_t k = 0; k < s.size(); ++k) {
      t.samples[k] = {s[k], position[k], tangent[k], angle[k], radius[k], aspect[k]};
    }
    // Added in schema 1 after the first tunnel files: optional on read.
    if (h5::exists(g->get(), "moment_radius_m")) {
      const auto moment = h5::read<double>(ctx, g->get(), "moment_radius_m");
      require_rows(ctx, moment, s.size(), where + "/moment_radius_m");
      for (std::size_t k = 0; k < s.size(); ++k)
        t.samples[k].moment_radius = moment[k];
    }
    if (h5::exists(g->get(), "wall_radius_m")) {
      const auto wall = h5::read<double>(ctx, g->get(), "wall_radius_m");
      require_rows(ctx, wall, s.size(), where + "/wall_radius_m");
      for (std::size_t k = 0; k < s.size(); ++k)
        t.samples[k].wall_radius = wall[k];
    }
    if (h5::exists(g->get(), "surface_grain_count")) {
      const auto surface = h5::read<std::uint32_t>(ctx, g->get(), "surface_grain_count");
      require_rows(ctx, surface, s.size(), where + "/surface_grain_count");
      for (std::size_t k = 0; k < s.size(); ++k)
        t.samples[k].surface_grain_count = surface[k];
    }
    t.surface_grains = h5::read<std::uint32_t>(ctx, g->get(), "surface_grains");
    t.surface_offsets = h5::read<std::uint64_t>(ctx, g->get(), "surface_offsets");
    if (t.surface_offsets.empty() || t.surface_offsets.back() != t.surface_grains.size()) {
      ctx.fail(where + "/surface_offsets does not end at the number of surface grains");
    }
    tunnels.push_back(std::move(t));
  }
  return tunnels;
}

std::vector<SimulationFrame> read_simulation(const Context& ctx, hid_t file, Progress& progress) {
  std::vector<SimulationFrame> frames;
  auto sim = h5::open_group(ctx, file, "simulation");
  if (!sim) {
    return frames;
  }
  auto group = h5::open_group(ctx, sim->get(), "frames");
  if (!group) {
    return frames;
  }
  const auto members = h5::member_names(ctx, group->get());
  for (std::size_t m = 0; m < members.size(); ++m) {
    progress.check_cancelled();
    progress.update(double(m) / double(members.size()));
    auto g = h5::open_group(ctx, group->get(), members[m]);
    const std::string where = "/simulation/frames/" + members[m];
    SimulationFrame f;
    f.frame_index = static_cast<std::int32_t>(h5::read_int_attribute(ctx, g->get(), "frame_index"));
    f.kinetic_energy = h5::read_double_attribute(ctx, g->get(), "kinetic_energy_J");
    f.unbalanced_force_ratio = h5::read_double_attribute(ctx, g->get(), "unbalanced_force_ratio");
    f.steps = h5::read_int_attribute(ctx, g->get(), "steps");
    f.time_step = h5::read_double_attribute(ctx, g->get(), "time_step_s");
    f.grain_rows = h5::read<std::uint32_t>(ctx, g->get(), "grain_rows");
    const std::size_t n = f.grain_rows.size();
    f.position = h5::read<Vec3>(ctx, g->get(), "position_m");
    f.orientation = h5::read<Quat>(ctx, g->get(), "orientation");
    f.velocity = h5::read<Vec3>(ctx, g->get(), "velocity_m_per_s");
    f.angular_velocity = h5::read<Vec3>(ctx, g->get(), "angular_velocity_rad_per_s");
    require_rows(ctx, f.position, n, where + "/position_m");
    require_rows(ctx, f.orientation, n, where + "/orientation");
    require_rows(ctx, f.velocity, n, where + "/velocity_m_per_s");
    require_rows(ctx, f.angular_velocity, n, where + "/angular_velocity_rad_per_s");
    const auto pairs = h5::read<std::array<std::uint32_t, 2>>(ctx, g->get(), "contact_pairs");
    const auto force = h5::read<Vec3>(ctx, g->get(), "contact_force_N");
    const auto branch = h5::read<Vec3>(ctx, g->get(), "contact_branch_m");
    const auto point = h5::read<Vec3>(ctx, g->get(), "contact_point_m");
    require_rows(ctx, force, pairs.size(), where + "/contact_force_N");
    require_rows(ctx, branch, pairs.size(), where + "/contact_branch_m");
    require_rows(ctx, point, pairs.size(), where + "/contact_point_m");
    f.contacts.resize(pairs.size());
    for (std::size_t c = 0; c < pairs.size(); ++c) {
      f.contacts[c] = {pairs[c][0], pairs[c][1], force[c], branch[c], point[c]};
    }
    const auto bond_pairs = h5::read<std::array<std::uint32_t, 2>>(ctx, g->get(), "bond_pairs");
    const auto intact = h5::read<std::uint8_t>(ctx, g->get(), "bond_intact");
    const auto fn = h5::read<Vec3>(ctx, g->get(), "bond_normal_force_N");
    const auto fs = h5::read<Vec3>(ctx, g->get(), "bond_shear_force_N");
    const auto moment = h5::read<Vec3>(ctx, g->get(), "bond_moment_N_m");
    require_rows(ctx, intact, bond_pairs.size(), where + "/bond_intact");
    require_rows(ctx, fn, bond_pairs.size(), where + "/bond_normal_force_N");
    require_rows(ctx, fs, bond_pairs.size(), where + "/bond_shear_force_N");
    require_rows(ctx, moment, bond_pairs.size(), where + "/bond_moment_N_m");
    f.bonds.resize(bond_pairs.size());
    for (std::size_t b = 0; b < bond_pairs.size(); ++b) {
      f.bonds[b] = {bond_pairs[b][0], bond_pairs[b][1], intact[b] != 0, fn[b], fs[b], moment[b]};
    }
    frames.push_back(std::move(f));
  }
  return frames;
}

std::vector<Provenance> read_provenance(const Context& ctx, hid_t file) {
  std::vector<Provenance> records;
  auto group = h5::open_group(ctx, file, "provenance");
  if (!group) {
    return records;
  }
  for (const std::string& stage : h5::member_names(ctx, group->get())) {
    auto g = h5::open_group(ctx, group->get(), stage);
    Provenance p;
    p.stage = stage;
    p.software_version = h5::read_string_attribute(ctx, g->get(), "software_version");
    p.created_utc = h5::read_string_attribute(ctx, g->get(), "created_utc");
    p.parameters_toml = h5::read_string_attribute(ctx, g->get(), "parameters_toml");
    const std::string inputs = h5::read_string_attribute(ctx, g->get(), "inputs");
    std::size_t begin = 0;
    while (begin < inputs.size()) {
      const std::size_t end = inputs.find('\n', begin);
      p.inputs.push_back(inputs.substr(begin, end - begin));
      begin = end == std::string::npos ? inputs.size() : end + 1;
    }
    records.push_back(std::move(p));
  }
  return records;
}

std::uint64_t dataset_rows(const Context& ctx, hid_t file, const std::string& group,
                           const std::string& name, std::size_t columns) {
  auto g = h5::open_group(ctx, file, group);
  if (!g || !h5::exists(g->get(), name)) {
    return 0;
  }
  return h5::read_shape(ctx, g->get(), name, columns);
}

std::uint64_t group_members(const Context& ctx, hid_t parent, const std::string& name) {
  auto g = h5::open_group(ctx, parent, name);
  return g ? h5::member_names(ctx, g->get()).size() : 0;
}

}  // namespace

void save_project(const Project& project, const std::filesystem::path& path, Progress progress) {
  const Context ctx{path.string()};
  // Refuse an invalid model before touching the disk.
  if (!project.grains.consistent()) {
    throw FileError("'" + path.string() + "': not saved: grain table columns differ in length");
  }
  if (!project.avatars.consistent()) {
    throw FileError("'" + path.string() + "': not saved: avatar arrays are inconsistent");
  }
  validate(project.parameters);

  h5::QuietErrors quiet;
  remove_stale_temporaries(path);  // of saves killed before they committed
  AtomicReplacement replacement(path);
  {
    Handle creation(H5Pcreate(H5P_FILE_CREATE), H5Pclose);
    if (!creation.valid() || H5Pset_userblock(creation.get(), detail::seal_bytes) < 0)
      ctx.fail("cannot prepare the project's seal");
    Handle file(
        H5Fcreate(replacement.temporary().c_str(), H5F_ACC_TRUNC, creation.get(), H5P_DEFAULT),
        h5::close_created_file);
    if (!file.valid()) {
      ctx.fail("cannot create '" + replacement.temporary().string() + "'");
    }
    const hid_t f = file.get();
    h5::write_attribute(ctx, f, "format", std::string(project_format_tag));
    h5::write_attribute(ctx, f, "schema_version", project_schema_version);
    h5::write_attribute(ctx, f, "software_version", std::string(version_string));
    h5::write_attribute(ctx, f, "name", project.name);
    progress.begin_step("saving project");
    write_container(ctx, f, project.container);
    {
      Handle g = h5::create_group(ctx, f, "parameters");
      h5::write_attribute(ctx, g.get(), "toml", parameters_to_toml(project.parameters));
    }
    write_provenance(ctx, f, project.provenance);
    write_scans(ctx, f, project.scans);
    write_porosity(ctx, f, project.porosity);
    progress.update(0.1);
    progress.check_cancelled();
    write_grains(ctx, f, project.grains);
    write_contacts(ctx, f, project.contacts);
    progress.update(0.2);
    progress.check_cancelled();
    write_avatars(ctx, f, project.avatars);
    progress.update(0.6);
    progress.check_cancelled();
    write_excavation(ctx, f, project.excavation);
    write_tunnels(ctx, f, project.tunnels);
    progress.update(0.7);
    progress.check_cancelled();
    write_simulation(ctx, f, project.simulation_frames);
    if (H5Fflush(f, H5F_SCOPE_GLOBAL) < 0 || !file.close()) {
      ctx.fail("cannot finish writing the project (disk full?)");
    }
  }
  detail::write_seal(replacement.temporary());
  replacement.commit();
  progress.update(1.0);
}

namespace {

/// What the simulation and every analysis take for granted of the grain table and the
/// contact list: one row per id, finite centroids, contacts between grains of the table.
void check_grains_and_contacts(const Context& ctx, const GrainTable& grains,
                               const ContactList& contacts) {
  std::vector<std::pair<std::uint32_t, std::size_t>> ids(grains.size());
  for (std::size_t row = 0; row < grains.size(); ++row) {
    ids[row] = {grains.id[row], row};
    const Vec3& c = grains.centroid[row];
    if (!std::isfinite(c[0]) || !std::isfinite(c[1]) || !std::isfinite(c[2]))
      ctx.fail("/grains: grain " + std::to_string(grains.id[row]) + " (row " + std::to_string(row) +
               ") has a centroid that is not a finite number; expected "
               "a position in m");
    for (const auto& [name, column] :
         {std::pair{"volume_m3", &grains.volume}, std::pair{"radius_m", &grains.radius},
          std::pair{"equivalent_radius_m", &grains.equivalent_radius}})
      if (row < column->size() && !((*column)[row] >= 0 && std::isfinite((*column)[row])))
        ctx.fail("/grains/" + std::string(name) + ": grain " + std::to_string(grains.id[row]) +
                 " (row " + std::to_string(row) + ") has " + std::to_string((*column)[row]) +
                 "; expected a finite size of at least 0");
  }
  std::sort(ids.begin(), ids.end());
  for (std::size_t k = 1; k < ids.size(); ++k)
    if (ids[k].first == ids[k - 1].first)
      ctx.fail("/grains: grain id " + std::to_string(ids[k].first) + " appears twice (rows " +
               std::to_string(ids[k - 1].second) + " and " + std::to_string(ids[k].second) +
               "); expected one row per grain");
  const auto known = [&](std::uint32_t id) {
    const auto it = std::lower_bound(ids.begin(), ids.end(), std::make_pair(id, std::size_t{0}));
    return it != ids.end() && it->first == id;
  };
  for (std::size_t k = 0; k < contacts.size(); ++k)
    for (std::uint32_t id : contacts.pairs[k])
      if (!known(id))
        ctx.fail("/contacts: contact " + std::to_string(k) + " names grain " + std::to_string(id) +
                 ", which is not in /grains; expected contacts between "
                 "the table's grains");
}

/// Every removal names a frame of the excavation (or none).
void check_excavation(const Context& ctx, const Excavation& excavation) {
  std::int32_t last = -1;
  for (const std::int32_t f : excavation.frame_indices)
    last = std::max(last, f);
  for (std::size_t row = 0; row < excavation.removal_frame.size(); ++row) {
    const std::int32_t f = excavation.removal_frame[row];
    if (f != Excavation::never_removed && (f < 0 || f > last))
      ctx.fail("/excavation/removal_frame: row " + std::to_string(row) + " is " +
               std::to_string(f) + "; expected " + std::to_string(Excavation::never_removed) +
               " (never removed) or a frame of the excavation, 0 to " + std::to_string(last));
  }
}

/// A scan's geometry is what every slice view and the tracking stand on.
void check_scans(const Context& ctx, const std::vector<Scan>& scans) {
  for (std::size_t k = 0; k < scans.size(); ++k) {
    const Volume& v = scans[k].volume;
    const std::string where = "/scans: scan " + std::to_string(k) + " ('" + scans[k].name + "')";
    for (int axis = 0; axis < 3; ++axis) {
      if (v.dims[axis] < 0 || v.dims[axis] > largest_slice_count)
        ctx.fail(where + " has " + std::to_string(v.dims[axis]) + " voxels along " + "xyz"[axis] +
                 "; expected 0 to " + std::to_string(largest_slice_count));
      const double mm = v.spacing[axis] * 1e3;
      if (v.voxel_count() > 0 && !plausible_voxel_mm(mm))
        ctx.fail(where + " has a voxel size of " + std::to_string(mm) + " mm along " + "xyz"[axis] +
                 "; expected " + std::to_string(smallest_voxel_mm) + " to " +
                 std::to_string(largest_voxel_mm) + " mm");
    }
  }
}

}  // namespace

namespace {

Project read_project(const std::filesystem::path& path, Progress progress, Seal seal) {
  const Context ctx{path.string()};
  h5::QuietErrors quiet;
  Handle file = open_project_file(path, ctx, seal);
  const hid_t f = file.get();
  progress.begin_step("loading project");
  Project p;
  p.name = h5::read_string_attribute(ctx, f, "name");
  p.container = read_container(ctx, f);
  if (auto g = h5::open_group(ctx, f, "parameters")) {
    try {
      p.parameters = parameters_from_toml(h5::read_string_attribute(ctx, g->get(), "toml"),
                                          path.string() + ":/parameters");
    } catch (const ParameterError& e) {
      throw FileError(e.what());
    }
  }
  p.provenance = read_provenance(ctx, f);
  p.scans = read_scans(ctx, f);
  p.porosity = read_porosity(ctx, f);
  progress.update(0.1);
  progress.check_cancelled();
  p.grains = read_grains(ctx, f);
  p.contacts = read_contacts(ctx, f);
  check_grains_and_contacts(ctx, p.grains, p.contacts);
  progress.update(0.2);
  progress.check_cancelled();
  p.avatars = read_avatars(ctx, f);
  progress.update(0.6);
  progress.check_cancelled();
  p.excavation = read_excavation(ctx, f);
  if (!p.excavation.removal_frame.empty() && p.excavation.removal_frame.size() != p.grains.size()) {
    ctx.fail("/excavation/removal_frame has " + std::to_string(p.excavation.removal_frame.size()) +
             " rows but /grains has " + std::to_string(p.grains.size()));
  }
  check_excavation(ctx, p.excavation);
  check_scans(ctx, p.scans);
  p.tunnels = read_tunnels(ctx, f);
  // Straight stretches are derived from the stored samples, not stored.
  for (Tunnel& t : p.tunnels)
    t.segments =
        tunnel::straight_segments(t.samples, p.parameters.tunnel.straight_tolerance_mm * 1e-3,
                                  p.parameters.tunnel.min_straight_mm * 1e-3);
  progress.update(0.7);
  Progress sim_progress = progress.sub_range(0.7, 1.0);
  p.simulation_frames = read_simulation(ctx, f, sim_progress);
  progress.update(1.0);
  return p;
}

}  // namespace

Project load_project(const std::filesystem::path& path, Progress progress) {
  return read_project(path, std::move(progress), Seal::check);
}

void reseal_project(const std::filesystem::path& path) {
  const Context ctx{path.string()};
  {
    h5::QuietErrors quiet;
    Handle file = open_project_file(path, ctx, Seal::ignore);
    Handle creation(H5Fget_create_plist(file.get()), H5Pclose);
    hsize_t user_block = 0;
    if (!creation.valid() || H5Pget_userblock(creation.get(), &user_block) < 0 ||
        user_block < detail::seal_bytes)
      throw FileError("'" + path.string() +
                      "': has no room for a seal (written before seals); it is read as it is");
  }
  // Every check of a load but the seal's: what is sealed must be a project.
  (void)read_project(path, {}, Seal::ignore);
  detail::write_seal(path);
}

ProjectSummary summarize_project(const std::filesystem::path& path) {
  const Context ctx{path.string()};
  h5::QuietErrors quiet;
  Handle file = open_project_file(path, ctx);
  const hid_t f = file.get();
  ProjectSummary s;
  s.schema_version = h5::read_int_attribute(ctx, f, "schema_version");
  s.software_version = h5::read_string_attribute(ctx, f, "software_version");
  s.name = h5::read_string_attribute(ctx, f, "name");
  s.scans = group_members(ctx, f, "scans");
  s.grains = dataset_rows(ctx, f, "grains", "id", 1);
  s.avatars = dataset_rows(ctx, f, "avatars", "grain_id", 1);
  s.avatar_nodes = dataset_rows(ctx, f, "avatars", "nodes_m", 3);
  s.tunnels = group_members(ctx, f, "tunnels");
  if (auto g = h5::open_group(ctx, f, "excavation")) {
    const auto removal = h5::read<std::int32_t>(ctx, g->get(), "removal_frame");
    for (const auto r : removal) {
      s.removed_grains += r != Excavation::never_removed ? 1 : 0;
    }
    s.frames = h5::read_shape(ctx, g->get(), "frame_indices", 1);
  }
  if (auto sim = h5::open_group(ctx, f, "simulation")) {
    s.simulation_frames = group_members(ctx, sim->get(), "frames");
  }
  if (auto g = h5::open_group(ctx, f, "provenance")) {
    s.stages = h5::member_names(ctx, g->get());
  }
  std::error_code ec;
  s.file_bytes = std::filesystem::file_size(path, ec);
  return s;
}

}  // namespace burrow::io
