#include "burrow/io/mesh_io.h"

#include <Eigen/Geometry>
#include <cstring>
#include <sstream>

#include "burrow/error.h"
#include "burrow/io/atomic_file.h"

namespace burrow::io {

namespace {

template <typename T>
void put(std::string& out, const T& value) {
  const auto* bytes = reinterpret_cast<const char*>(&value);
  out.append(bytes, sizeof(T));
}

}  // namespace

void write_stl(const avatar::TriangleMesh& mesh, const std::filesystem::path& path) {
  if (mesh.triangles.size() > 0xffffffffu)
    throw FileError("'" + path.string() + "': too many triangles for STL");
  std::string out;
  out.reserve(84 + 50 * mesh.triangles.size());
  std::string header = "Burrow avatar surfaces, millimetres";
  header.resize(80, ' ');
  out += header;
  put(out, static_cast<std::uint32_t>(mesh.triangles.size()));
  for (const auto& t : mesh.triangles) {
    Eigen::Vector3f v[3];
    for (int c = 0; c < 3; ++c) {
      const auto& p = mesh.vertices[t[c]];
      v[c] = Eigen::Vector3f(p[0], p[1], p[2]) * 1e3f;
    }
    Eigen::Vector3f n = (v[1] - v[0]).cross(v[2] - v[0]);
    if (n.norm() > 0)
      n.normalize();
    for (int c = 0; c < 3; ++c)
      put(out, n[c]);
    for (const auto& p : v)
      for (int c = 0; c < 3; ++c)
        put(out, p[c]);
    put(out, std::uint16_t{0});
  }
  write_file_atomically(path, out);
}

void write_vtp(const avatar::TriangleMesh& mesh, const std::filesystem::path& path) {
  const std::uint64_t points = mesh.vertices.size(), cells = mesh.triangles.size();
  // Appended arrays, each preceded by its byte count (header_type UInt64).
  std::string data;
  std::uint64_t offsets[4] = {};
  auto append_array = [&](int slot, const void* bytes, std::uint64_t size) {
    offsets[slot] = data.size();
    put(data, size);
    data.append(static_cast<const char*>(bytes), size);
  };
  append_array(0, mesh.vertices.data(), points * sizeof(float) * 3);
  append_array(1, mesh.triangles.data(), cells * sizeof(std::uint32_t) * 3);
  std::vector<std::uint32_t> ends(cells);
  for (std::uint64_t c = 0; c < cells; ++c)
    ends[c] = static_cast<std::uint32_t>(3 * (c + 1));
  append_array(2, ends.data(), cells * sizeof(std::uint32_t));
  append_array(3, mesh.triangle_grain.data(), cells * sizeof(std::uint32_t));
  std::ostringstream xml;
  xml << "<?xml version=\"1.0\"?>\n"
      << "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" "
         "header_type=\"UInt64\">\n"
      << "  <PolyData>\n"
      << "    <Piece NumberOfPoints=\"" << points << "\" NumberOfPolys=\"" << cells << "\">\n"
      << "      <Points>\n"
      << "        <DataArray type=\"Float32\" NumberOfComponents=\"3\" format=\"appended\" "
         "offset=\""
      << offsets[0] << "\"/>\n"
      << "      </Points>\n"
      << "      <Polys>\n"
      << "        <DataArray type=\"UInt32\" Name=\"connectivity\" format=\"appended\" offset=\""
      << offsets[1] << "\"/>\n"
      << "        <DataArray type=\"UInt32\" Name=\"offsets\" format=\"appended\" offset=\""
      << offsets[2] << "\"/>\n"
      << "      </Polys>\n"
      << "      <CellData Scalars=\"grain_id\">\n"
      << "        <DataArray type=\"UInt32\" Name=\"grain_id\" format=\"appended\" offset=\""
      << offsets[3] << "\"/>\n"
      << "      </CellData>\n"
      << "    </Piece>\n"
      << "  </PolyData>\n"
      << "  <AppendedData encoding=\"raw\">\n   _";
  std::string out = xml.str();
  out += data;
  out += "\n  </AppendedData>\n</VTKFile>\n";
  write_file_atomically(path, out);
}

}  // namespace burrow::io
