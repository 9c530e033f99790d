#include "burrow/segment/container_detection.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "burrow/error.h"
#include "burrow/io/scan_slabs.h"
#include "parallel.h"

namespace burrow::segment {

namespace {

constexpr int sectors = 72;

// The outline of a slice's grain voxels: per row the first and last grain voxel along x,
// per column along y (world m). The farthest grain voxel from the axis in a sector is on
// it, up to the width of a sector. Grain voxels are those brighter than the threshold with
// their four in-plane neighbours too (specks of one voxel do not count; the wall fit adds
// the eroded voxel back).
struct SliceOutline {
  std::size_t solid = 0;  ///< grain voxels in the slice
  std::vector<std::array<double, 2>> points;
};

std::vector<SliceOutline> slice_outlines(const Volume& scan, double threshold) {
  const Index3& n = scan.dims;
  std::vector<SliceOutline> out(static_cast<std::size_t>(n[2]));
  io::for_each_slab(
      scan, io::pass_slab_slices(scan),
      [&](const io::SlabView& slab, std::int64_t z_begin, std::int64_t z_end) {
        parallel::for_each(z_begin, z_end, [&](std::int64_t k) {
          const auto nx = static_cast<std::size_t>(n[0]), ny = static_cast<std::size_t>(n[1]);
          std::vector<std::uint8_t> bright(nx * ny), grain(nx * ny, 0);
          const std::size_t base = static_cast<std::size_t>(k) * nx * ny;
          for (std::size_t i = 0; i < nx * ny; ++i)
            bright[i] = slab.value(base + i) > threshold ? 1 : 0;
          SliceOutline& o = out[static_cast<std::size_t>(k)];
          for (std::size_t j = 1; j + 1 < ny; ++j)
            for (std::size_t i = 1; i + 1 < nx; ++i) {
              const std::size_t q = i + nx * j;
              grain[q] =
                  bright[q] & bright[q - 1] & bright[q + 1] & bright[q - nx] & bright[q + nx];
              o.solid += grain[q];
            }
          const auto world = [&](std::size_t i, std::size_t j) {
            return std::array<double, 2>{scan.origin[0] + double(i) * scan.spacing[0],
                                         scan.origin[1] + double(j) * scan.spacing[1]};
          };
          for (std::size_t j = 0; j < ny; ++j) {
            std::size_t first = nx, last = 0;
            for (std::size_t i = 0; i < nx; ++i)
              if (grain[i + nx * j] != 0)
                first = std::min(first, i), last = i;
            if (first < nx) {
              o.points.push_back(world(first, j));
              o.points.push_back(world(last, j));
            }
          }
          for (std::size_t i = 0; i < nx; ++i) {
            std::size_t first = ny, last = 0;
            for (std::size_t j = 0; j < ny; ++j)
              if (grain[i + nx * j] != 0)
                first = std::min(first, j), last = j;
            if (first < ny) {
              o.points.push_back(world(i, first));
              o.points.push_back(world(i, last));
            }
          }
        });
      });
  return out;
}

struct SlicePoints {
  std::size_t solid = 0;
  std::array<double, sectors> radius{};  ///< m from the axis; < 0: no grain voxel
  std::array<double, sectors> x{}, y{};  ///< the farthest grain voxel's centre (m)
  [[nodiscard]] int filled() const {
    return static_cast<int>(
        std::count_if(radius.begin(), radius.end(), [](double r) { return r >= 0; }));
  }
};

// Per slice, the farthest outline point from (cx, cy) in each sector.
std::vector<SlicePoints> farthest_points(const std::vector<SliceOutline>& outlines, double cx,
                                         double cy) {
  std::vector<SlicePoints> out(outlines.size());
  parallel::for_each(std::size_t{0}, outlines.size(), [&](std::size_t k) {
    SlicePoints& s = out[k];
    s.radius.fill(-1);
    s.solid = outlines[k].solid;
    for (const auto& [x, y] : outlines[k].points) {
      const double r = std::hypot(x - cx, y - cy);
      const double a = std::atan2(y - cy, x - cx) + std::numbers::pi;
      const auto sector = static_cast<std::size_t>(
          std::min(sectors - 1, static_cast<int>(a / (2 * std::numbers::pi) * sectors)));
      if (r > s.radius[sector]) {
        s.radius[sector] = r;
        s.x[sector] = x;
        s.y[sector] = y;
      }
    }
  });
  return out;
}

// Algebraic (Kåsa) circle fit: x² + y² + D x + E y + F = 0 in the least-squares sense.
bool fit_circle(const SlicePoints& s, double& cx, double& cy) {
  double m[3][4] = {};
  for (int q = 0; q < sectors; ++q) {
    if (s.radius[static_cast<std::size_t>(q)] < 0)
      continue;
    const double x = s.x[static_cast<std::size_t>(q)], y = s.y[static_cast<std::size_t>(q)];
    const double row[3] = {x, y, 1}, rhs = -(x * x + y * y);
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b)
        m[a][b] += row[a] * row[b];
      m[a][3] += row[a] * rhs;
    }
  }
  // Gaussian elimination with partial pivoting on the 3 × 3 normal equations.
  for (int c = 0; c < 3; ++c) {
    int pivot = c;
    for (int r = c + 1; r < 3; ++r)
      if (std::abs(m[r][c]) > std::abs(m[pivot][c]))
        pivot = r;
    if (std::abs(m[pivot][c]) < 1e-300)
      return false;
    for (int b = 0; b < 4; ++b)
      std::swap(m[c][b], m[pivot][b]);
    for (int r = 0; r < 3; ++r) {
      if (r == c)
        continue;
      const double f = m[r][c] / m[c][c];
      for (int b = c; b < 4; ++b)
        m[r][b] -= f * m[c][b];
    }
  }
  cx = -0.5 * m[0][3] / m[0][0];
  cy = -0.5 * m[1][3] / m[1][1];
  return std::isfinite(cx) && std::isfinite(cy);
}

// A grey value that separates the grains from everything darker (pore, wall, the air
// outside): the valley of the smoothed histogram between its brightest substantial peak
// (the grains) and the next substantial peak below it. The air outside a container can be
// the largest peak of all, so the pore and solid peaks of segmentation do not serve here.
double grain_threshold(const Volume& scan, const std::string& scan_name) {
  const io::ValueRange range = io::value_range(scan);
  if (range.first_non_finite < static_cast<std::size_t>(scan.voxel_count()))
    throw FileError("'" + scan_name +
                    "': no container found: NaN or infinite voxels; expected finite grey values");
  const double lo = range.lo, hi = range.hi;
  if (!(hi > lo))
    throw FileError("'" + scan_name + "': no container found: every voxel has the grey value " +
                    std::to_string(lo) + "; expected grains brighter than what surrounds them");
  constexpr int bins = 512;
  std::vector<double> h(bins, 0);
  const double width = (hi - lo) / bins;
  io::for_each_slab(
      scan, io::pass_slab_slices(scan), [&](const io::SlabView& slab, std::int64_t, std::int64_t) {
        for (std::size_t i = slab.first; i < slab.first + slab.count; ++i)
          h[static_cast<std::size_t>(std::min(bins - 1.0, (slab.value(i) - lo) / width))] += 1;
      });
  for (int pass = 0; pass < 3; ++pass) {  // a box of 9 bins, three times: about Gaussian
    std::vector<double> s(bins, 0);
    for (int b = 0; b < bins; ++b) {
      double sum = 0;
      int n = 0;
      for (int q = std::max(0, b - 4); q <= std::min(bins - 1, b + 4); ++q, ++n)
        sum += h[static_cast<std::size_t>(q)];
      s[static_cast<std::size_t>(b)] = sum / n;
    }
    h = std::move(s);
  }
  const double tallest = *std::max_element(h.begin(), h.end());
  std::vector<int> peaks;  // substantial local maxima, darkest first
  for (int b = 0; b < bins; ++b) {
    const double v = h[static_cast<std::size_t>(b)];
    const bool left = b == 0 || v > h[static_cast<std::size_t>(b - 1)];
    const bool right = b + 1 == bins || v >= h[static_cast<std::size_t>(b + 1)];
    if (left && right && v >= 0.05 * tallest)
      peaks.push_back(b);
  }
  if (peaks.size() < 2)
    throw FileError(
        "'" + scan_name +
        "': no container found: one grey-value peak; expected grains brighter than what "
        "surrounds them");
  // The next peak down that a real valley (below 70 % of the lower peak) parts from the
  // grains' peak; shoulders of the same peak do not count.
  const int solid = peaks.back();
  for (std::size_t q = peaks.size() - 1; q-- > 0;) {
    const int below = peaks[q];
    const auto valley = std::min_element(h.begin() + below, h.begin() + solid + 1) - h.begin();
    const double lower =
        std::min(h[static_cast<std::size_t>(below)], h[static_cast<std::size_t>(solid)]);
    if (h[static_cast<std::size_t>(valley)] < 0.7 * lower)
      return lo + (double(valley) + 0.5) * width;
  }
  throw FileError("'" + scan_name +
                  "': no container found: no valley below the brightest grey-value peak; expected "
                  "grains brighter "
                  "than what surrounds them");
}

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

}  // namespace

ContainerDetection detect_container(const Volume& scan, const std::string& scan_name,
                                    Progress progress) {
  progress.begin_step("finding the container");
  if (scan.voxel_count() == 0 || (!scan.in_memory() && scan.source_path.empty()))
    throw FileError("'" + scan_name + "': no voxels, in memory or in a file; expected a scan");
  if (!(scan.spacing[0] > 0))
    throw FileError("'" + scan_name + "': voxel size " + std::to_string(scan.spacing[0] * 1e3) +
                    " mm; expected a positive size");
  const std::vector<SliceOutline> outlines = slice_outlines(scan, grain_threshold(scan, scan_name));
  const Index3& n = scan.dims;
  const double voxel = scan.spacing[0];
  const auto refuse = [&](const std::string& why) {
    return FileError("'" + scan_name + "': no container found (" + why +
                     "); give its geometry with --container X Y Z R_BOTTOM R_TOP HEIGHT");
  };

  // A first axis: the middle of the scan's xy extent. Then twice: the farthest grain
  // voxels per sector about the current axis, a circle through them per slice, the median
  // centre as the new axis (the second round sees the sectors from the right place).
  double cx = scan.origin[0] + 0.5 * double(n[0] - 1) * scan.spacing[0];
  double cy = scan.origin[1] + 0.5 * double(n[1] - 1) * scan.spacing[1];
  std::vector<SlicePoints> points;
  std::vector<std::int64_t> used;  // slices that take part in the fit
  for (int round = 0; round < 3; ++round) {
    progress.check_cancelled();
    points = farthest_points(outlines, cx, cy);
    progress.update((round + 1) / 4.0);
    if (round == 2)
      break;
    std::vector<double> xs, ys;
    for (std::int64_t k = 0; k < n[2]; ++k) {
      double x = 0, y = 0;
      if (points[static_cast<std::size_t>(k)].filled() >= sectors / 2 &&
          fit_circle(points[static_cast<std::size_t>(k)], x, y)) {
        xs.push_back(x);
        ys.push_back(y);
      }
    }
    if (xs.size() < 8)
      throw refuse(std::to_string(xs.size()) +
                   " slices hold grains all around; expected at least 8");
    cx = median(xs);
    cy = median(ys);
  }

  // The frustum's radius as a straight line in z through each slice's 90th-percentile
  // sector radius (the median leans with how the grains layer against the floor and the
  // surface), over the slices that hold grains all around (the sand's top and bottom
  // slices, crossed by few grains, would pull it in).
  std::vector<double> zs, rs;
  for (std::int64_t k = 0; k < n[2]; ++k) {
    const SlicePoints& s = points[static_cast<std::size_t>(k)];
    if (s.filled() < sectors * 3 / 4)
      continue;
    std::vector<double> r;
    for (double v : s.radius)
      if (v >= 0)
        r.push_back(v);
    zs.push_back(scan.origin[2] + double(k) * scan.spacing[2]);
    std::sort(r.begin(), r.end());
    rs.push_back(r[static_cast<std::size_t>(0.9 * double(r.size() - 1))]);
    used.push_back(k);
  }
  if (zs.size() < 8)
    throw refuse(std::to_string(zs.size()) + " slices hold grains all around; expected at least 8");
  double mz = 0, mr = 0;
  for (std::size_t q = 0; q < zs.size(); ++q)
    mz += zs[q], mr += rs[q];
  mz /= double(zs.size());
  mr /= double(zs.size());
  double szz = 0, szr = 0;
  for (std::size_t q = 0; q < zs.size(); ++q) {
    szz += (zs[q] - mz) * (zs[q] - mz);
    szr += (zs[q] - mz) * (rs[q] - mr);
  }
  const double slope = szz > 0 ? szr / szz : 0;
  // The wall: out to the upper envelope of the farthest voxels — grains touch it in some
  // slice of every sector — taken as the 98th percentile of their excess over the line,
  // plus the voxel the speck filter eroded and half a voxel (the outermost voxel centre
  // of a grain lies up to half a voxel inside its surface).
  std::vector<double> excess;
  double sum2 = 0;
  for (const std::int64_t k : used) {
    const SlicePoints& s = points[static_cast<std::size_t>(k)];
    const double z = scan.origin[2] + double(k) * scan.spacing[2];
    for (double v : s.radius)
      if (v >= 0)
        excess.push_back(v - (mr + slope * (z - mz)));
  }
  std::sort(excess.begin(), excess.end());
  const double envelope =
      excess[static_cast<std::size_t>(0.98 * double(excess.size() - 1))] + 1.5 * voxel;
  for (double e : excess)
    sum2 += (e - envelope) * (e - envelope);

  // The floor: a voxel and a half below the lowest slice holding at least a thousandth of
  // the median grain voxels of the fitted slices (a stray bright cluster below the sand
  // does not count; a grain resting on the floor has its lowest voxel centre within a voxel
  // above it, and the half keeps that slice clear of the mask's one-voxel margin).
  std::vector<double> counts;
  for (const std::int64_t k : used)
    counts.push_back(double(points[static_cast<std::size_t>(k)].solid));
  const double least = 1e-3 * median(counts);
  std::int64_t lowest = -1;
  for (std::int64_t k = 0; k < n[2] && lowest < 0; ++k)
    if (double(points[static_cast<std::size_t>(k)].solid) >= std::max(1.0, least))
      lowest = k;
  const double floor_z = scan.origin[2] + (double(lowest) - 1.5) * scan.spacing[2];
  const double top_z = scan.origin[2] + double(n[2] - 1) * scan.spacing[2];

  ContainerDetection out;
  out.container.axis_center = {cx, cy, floor_z};
  out.container.bottom_radius = mr + envelope + slope * (floor_z - mz);
  out.container.top_radius = mr + envelope + slope * (top_z - mz);
  out.container.height = top_z - floor_z;
  out.slices = used.size();
  out.rms_residual = std::sqrt(sum2 / double(excess.size()));
  if (!(out.container.bottom_radius > 0 && out.container.top_radius > 0))
    throw refuse("the fitted radius is not positive");
  progress.update(1);
  return out;
}

}  // namespace burrow::segment
