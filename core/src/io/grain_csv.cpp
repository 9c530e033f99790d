#include "burrow/io/grain_csv.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "burrow/segment/grain_shape.h"

namespace burrow::io {

std::string grains_csv(const Project& p) {
  const double density = p.parameters.dem.density;
  std::ostringstream out;
  out << "id,voxels,volume_mm3,equivalent_radius_mm,radius_mm,x_mm,y_mm,z_mm,"
         "axis_a_mm,axis_b_mm,axis_c_mm,elongation,flatness,surface_area_mm2,sphericity,"
         "coordination,removal_frame,flags\n";
  char line[640];
  const auto& g = p.grains;
  for (std::size_t r = 0; r < g.size(); ++r) {
    const auto shape = segment::shape_descriptors(g.principal_inertia[r], density * g.volume[r]);
    const int removal = r < p.excavation.removal_frame.size() ? p.excavation.removal_frame[r] : -1;
    std::snprintf(line, sizeof line,
                  "%u,%lld,%.6g,%.6g,%.6g,%.6f,%.6f,%.6f,%.6g,%.6g,%.6g,%.4f,%.4f,%.6g,%.4f,%u,%d,"
                  "%u\n",
                  g.id[r], static_cast<long long>(g.voxel_count[r]), g.volume[r] * 1e9,
                  g.equivalent_radius[r] * 1e3, g.radius[r] * 1e3, g.centroid[r][0] * 1e3,
                  g.centroid[r][1] * 1e3, g.centroid[r][2] * 1e3, shape.axes[0] * 1e3,
                  shape.axes[1] * 1e3, shape.axes[2] * 1e3, shape.elongation, shape.flatness,
                  g.surface_area[r] * 1e6, g.sphericity[r], g.coordination[r], removal, g.flags[r]);
    out << line;
  }
  return out.str();
}

std::string contacts_csv(const ContactList& contacts) {
  std::ostringstream out;
  out << "grain_a,grain_b,area_mm2\n";
  char line[128];
  for (std::size_t c = 0; c < contacts.size(); ++c) {
    std::snprintf(line, sizeof line, "%u,%u,%.6g\n", contacts.pairs[c][0], contacts.pairs[c][1],
                  contacts.area[c] * 1e6);
    out << line;
  }
  return out.str();
}

std::string porosity_csv(const PorosityField& f) {
  std::string out;
  char line[160];
  std::snprintf(line, sizeof line,
                "# windows of %.9g x %.9g x %.9g mm (asked: %.9g mm), bulk porosity = %.9g\n",
                f.step[0] * 1e3, f.step[1] * 1e3, f.step[2] * 1e3, f.window * 1e3, f.bulk);
  out += line;
  out += "x_mm,y_mm,z_mm,porosity\n";
  for (std::int64_t k = 0; k < f.dims[2]; ++k)
    for (std::int64_t j = 0; j < f.dims[1]; ++j)
      for (std::int64_t i = 0; i < f.dims[0]; ++i) {
        const float v = f.porosity[static_cast<std::size_t>(i + f.dims[0] * (j + f.dims[1] * k))];
        if (std::isnan(v))
          continue;
        std::snprintf(line, sizeof line, "%.6f,%.6f,%.6f,%.6f\n",
                      (f.origin[0] + double(i) * f.step[0]) * 1e3,
                      (f.origin[1] + double(j) * f.step[1]) * 1e3,
                      (f.origin[2] + double(k) * f.step[2]) * 1e3, double(v));
        out += line;
      }
  return out;
}

}  // namespace burrow::io
