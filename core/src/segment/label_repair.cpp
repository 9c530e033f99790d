#include "burrow/segment/label_repair.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <span>
#include <utility>

#include "burrow/error.h"
#include "burrow/segment/label_contacts.h"
#include "marker_watershed.h"

namespace burrow::segment {

namespace {

// Per label: voxel count, first and second moments of the voxel centres, bounding box.
struct LabelMoments {
  double count = 0;
  double s[3] = {0, 0, 0};
  double ss[6] = {0, 0, 0, 0, 0, 0};  // xx, yy, zz, xy, xz, yz
  std::int64_t lo[3] = {INT64_MAX, INT64_MAX, INT64_MAX}, hi[3] = {-1, -1, -1};

  void add(std::int64_t i, std::int64_t j, std::int64_t k) {
    const double x = double(i), y = double(j), z = double(k);
    count += 1;
    s[0] += x, s[1] += y, s[2] += z;
    ss[0] += x * x, ss[1] += y * y, ss[2] += z * z, ss[3] += x * y, ss[4] += x * z, ss[5] += y * z;
    const std::int64_t v[3] = {i, j, k};
    for (int a = 0; a < 3; ++a)
      lo[a] = std::min(lo[a], v[a]), hi[a] = std::max(hi[a], v[a]);
  }
  [[nodiscard]] double excess() const {
    if (count < 1)
      return 0;
    const double m[3] = {s[0] / count, s[1] / count, s[2] / count};
    const double c = 1.0 / 12.0;  // a unit cube's own variance along each axis
    const std::array<double, 9> cov{ss[0] / count - m[0] * m[0] + c, ss[3] / count - m[0] * m[1],
                                    ss[4] / count - m[0] * m[2],     ss[3] / count - m[0] * m[1],
                                    ss[1] / count - m[1] * m[1] + c, ss[5] / count - m[1] * m[2],
                                    ss[4] / count - m[0] * m[2],     ss[5] / count - m[1] * m[2],
                                    ss[2] / count - m[2] * m[2] + c};
    return ellipsoid_excess(count, cov);
  }
};

// Indexed by label (labels are dense: 1..max); entries of absent labels have count 0.
std::vector<LabelMoments> moments_of(const Volume& labels, std::uint32_t max_label) {
  const Index3& n = labels.dims;
  const auto v = labels.as<std::uint32_t>();
  std::vector<LabelMoments> out(static_cast<std::size_t>(max_label) + 1);
  std::size_t q = 0;
  for (std::int64_t k = 0; k < n[2]; ++k)
    for (std::int64_t j = 0; j < n[1]; ++j)
      for (std::int64_t i = 0; i < n[0]; ++i, ++q)
        if (v[q] != 0)
          out[v[q]].add(i, j, k);
  return out;
}

std::uint32_t find(std::vector<std::uint32_t>& parent, std::uint32_t x) {
  while (parent[x] != x)
    x = parent[x] = parent[parent[x]];
  return x;
}

// The label's voxels in its bounding box re-segmented alone: parts (as labels 1..m of
// `parts`, 0 outside the label) and m; m < 2 when it does not split.
std::uint32_t resplit(const Volume& labels, std::uint32_t label, const LabelMoments& box, double h,
                      std::vector<std::uint32_t>& parts, Index3& dims, Index3& origin) {
  for (int a = 0; a < 3; ++a) {
    origin[a] = std::max<std::int64_t>(0, box.lo[a] - 1);
    dims[a] = std::min<std::int64_t>(labels.dims[a] - 1, box.hi[a] + 1) - origin[a] + 1;
  }
  detail::Watershed split;
  const std::span<std::uint16_t> m = split.solid_mask(dims);
  const auto v = labels.as<std::uint32_t>();
  for (std::int64_t k = 0, q = 0; k < dims[2]; ++k)
    for (std::int64_t j = 0; j < dims[1]; ++j)
      for (std::int64_t i = 0; i < dims[0]; ++i, ++q) {
        const auto g = static_cast<std::size_t>(
            (origin[0] + i) +
            labels.dims[0] * ((origin[1] + j) + labels.dims[1] * (origin[2] + k)));
        m[static_cast<std::size_t>(q)] = v[g] == label ? 1 : 0;
      }
  detail::marker_watershed(split, h, {}, 2);
  const auto markers = static_cast<std::uint32_t>(split.markers);
  if (markers < 2)
    return markers;
  parts.assign(split.labels.begin(), split.labels.end());
  return markers;
}

}  // namespace

double ellipsoid_excess(double voxels, const std::array<double, 9>& c) {
  const double det = c[0] * (c[4] * c[8] - c[5] * c[7]) - c[1] * (c[3] * c[8] - c[5] * c[6]) +
                     c[2] * (c[3] * c[7] - c[4] * c[6]);
  if (!(voxels > 0) || !(det > 0))
    return 0;
  return 4.0 / 3.0 * std::numbers::pi * std::sqrt(125 * det) / voxels - 1;
}

LabelRepairReport repair_labels(Volume& labels, const LabelRepairOptions& o, Progress progress) {
  if (labels.type != VoxelType::uint32 || !labels.in_memory())
    throw FileError("'" + labels.source_path + "': labels must be an in-memory uint32 volume");
  progress.begin_step("checking for cut and merged grains");
  LabelRepairReport report;
  auto v = labels.as<std::uint32_t>();
  std::uint32_t max_label = 0;
  for (const std::uint32_t l : v)
    max_label = std::max(max_label, l);
  std::vector<LabelMoments> moments = moments_of(labels, max_label);
  report.labels_before = static_cast<std::size_t>(std::count_if(
      moments.begin(), moments.end(), [](const LabelMoments& m) { return m.count > 0; }));
  progress.update(0.2);

  // Cut grains: a shared face larger than a fraction of the smaller one's cross-section.
  const ContactList contacts = find_label_contacts(labels, 1);
  const double voxel_volume = labels.spacing[0] * labels.spacing[1] * labels.spacing[2];
  std::vector<std::uint32_t> parent(static_cast<std::size_t>(max_label) + 1);
  std::iota(parent.begin(), parent.end(), 0u);
  for (std::size_t c = 0; c < contacts.size(); ++c) {
    const auto [a, b] = contacts.pairs[c];
    // In m² both: the contact area mixes faces of all three orientations.
    const double smaller = std::min(moments[a].count, moments[b].count) * voxel_volume;
    const double r_eq = std::cbrt(3 * smaller / (4 * std::numbers::pi));
    if (contacts.area[c] > o.merge_face_fraction * std::numbers::pi * r_eq * r_eq) {
      report.merged.push_back({a, b});
      if (o.repair)
        parent[find(parent, std::max(a, b))] = find(parent, std::min(a, b));
    }
  }
  if (o.repair && !report.merged.empty()) {
    for (std::uint32_t& l : v)
      if (l != 0)
        l = find(parent, l);
    moments = moments_of(labels, max_label);
  }
  progress.update(0.5);

  // Merged grains: an inertia-equivalent ellipsoid much larger than the label.
  std::vector<std::uint32_t> suspects;  // in label order
  for (std::size_t label = 1; label < moments.size(); ++label)
    if (moments[label].count > 0 && moments[label].excess() > o.split_excess)
      suspects.push_back(static_cast<std::uint32_t>(label));
  std::uint32_t next = max_label + 1;
  for (const std::uint32_t label : suspects) {
    progress.check_cancelled();
    const LabelMoments& m = moments[label];
    std::vector<std::uint32_t> parts;
    Index3 dims{}, origin{};
    const std::uint32_t count = resplit(labels, label, m, o.split_h_voxels, parts, dims, origin);
    bool accepted = false;
    if (count >= 2) {
      std::vector<LabelMoments> part(count + 1);
      for (std::int64_t k = 0, q = 0; k < dims[2]; ++k)
        for (std::int64_t j = 0; j < dims[1]; ++j)
          for (std::int64_t i = 0; i < dims[0]; ++i, ++q)
            if (parts[static_cast<std::size_t>(q)] != 0)
              part[parts[static_cast<std::size_t>(q)]].add(i, j, k);
      accepted = true;
      double worst = 0;
      for (std::uint32_t p = 1; p <= count; ++p) {
        accepted = accepted && part[p].count >= double(o.min_grain_voxels);
        worst = std::max(worst, part[p].excess());
      }
      accepted = accepted && worst < m.excess();
      if (accepted && o.repair) {
        std::vector<std::uint32_t> id(count + 1, label);
        for (std::uint32_t p = 2; p <= count; ++p)
          id[p] = next++;
        for (std::int64_t k = 0, q = 0; k < dims[2]; ++k)
          for (std::int64_t j = 0; j < dims[1]; ++j)
            for (std::int64_t i = 0; i < dims[0]; ++i, ++q)
              if (const std::uint32_t p = parts[static_cast<std::size_t>(q)]; p != 0)
                v[static_cast<std::size_t>(
                    (origin[0] + i) +
                    labels.dims[0] * ((origin[1] + j) + labels.dims[1] * (origin[2] + k)))] = id[p];
      }
    }
    (accepted ? report.split : report.unresolved).push_back(label);
  }
  progress.update(0.9);

  // Renumber 1..n by decreasing size (ties: the smaller old label first), and name the
  // reported labels as they now are.
  if (o.repair && (!report.merged.empty() || !report.split.empty())) {
    std::vector<std::uint64_t> size(static_cast<std::size_t>(next), 0);
    for (const std::uint32_t l : v)
      if (l != 0)
        ++size[l];
    std::vector<std::uint32_t> order;
    for (std::uint32_t l = 1; l < next; ++l)
      if (size[l] > 0)
        order.push_back(l);
    std::stable_sort(order.begin(), order.end(),
                     [&](std::uint32_t a, std::uint32_t b) { return size[a] > size[b]; });
    std::vector<std::uint32_t> renumber(static_cast<std::size_t>(next), 0);
    for (std::size_t r = 0; r < order.size(); ++r)
      renumber[order[r]] = static_cast<std::uint32_t>(r + 1);
    for (std::uint32_t& l : v)
      if (l != 0)
        l = renumber[l];
    for (auto& pair : report.merged)
      pair = {renumber[find(parent, pair[0])], renumber[find(parent, pair[1])]};
    for (std::uint32_t& l : report.split)
      l = renumber[l];
    for (std::uint32_t& l : report.unresolved)
      l = renumber[l];
    report.labels_after = order.size();
  } else {
    report.labels_after = report.labels_before;
  }
  progress.update(1);
  return report;
}

}  // namespace burrow::segment
