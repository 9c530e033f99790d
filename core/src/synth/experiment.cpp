#include "burrow/synth/experiment.h"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>
#include <string>
#include <thread>
#include <unordered_set>
#include <vector>

#include "burrow/error.h"
#include "burrow/io/atomic_file.h"
#include "burrow/io/removal_import.h"
#include "burrow/io/volume_io.h"
#include "burrow/segment/label_statistics.h"
#include "burrow/synth/sphere_packing.h"
#include "burrow/version.h"
#include "io/hdf5_file.h"
#include "io/project_groups.h"

namespace burrow::synth {

namespace fs = std::filesystem;

ExperimentOptions experiment_preset(std::string_view name) {
  ExperimentOptions o;
  o.preset = std::string(name);
  if (name == "tiny") {
    o.grains = 300;
    o.frames = 4;
    o.tunnels_min = o.tunnels_max = 1;
  } else if (name == "demo") {
    o.grains = 3000;
    o.frames = 12;
    o.tunnels_min = 2;
    o.tunnels_max = 3;
  } else if (name == "paper") {
    o.grains = 60000;
    o.frames = 52;
    o.missing_frames = {30, 31, 32};  // the scanner stopped overnight
    o.tunnels_min = 2;
    o.tunnels_max = 3;
  } else {
    throw ParameterError("unknown preset '" + std::string(name) +
                         "'; expected tiny, demo or paper");
  }
  return o;
}

double TunnelTruth::length() const {
  double total = 0;
  for (std::size_t k = 1; k < vertices.size(); ++k) {
    const Vec3& a = vertices[k - 1];
    const Vec3& b = vertices[k];
    total += std::hypot(b[0] - a[0], b[1] - a[1], b[2] - a[2]);
  }
  return total;
}

namespace {

// Grey levels of the raw 16-bit scan. After normalisation (pore → 64, solid → 191) the
// midpoint of pore and solid is 128.
constexpr double pore_grey = 12000, solid_grey = 36000, wall_grey = 21000, air_grey = 3000;
constexpr double wall_thickness = 1.5e-3;  // plastic container wall (m)

// Paper container proportions: R0 = 35 mm, R1 = 49 mm, H = 114 mm; sand to 80 % height.
constexpr double bottom_ratio = 35.0 / 114.0, top_ratio = 49.0 / 114.0, fill_ratio = 0.8;

double ramp(double signed_distance, double voxel) {
  return std::clamp(0.5 - signed_distance / voxel, 0.0, 1.0);
}

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// A standard normal value determined by (seed, index) alone, so noise does not depend on
// slab sizes or thread counts.
double counter_normal(std::uint64_t seed, std::uint64_t index) {
  const std::uint64_t h = splitmix64(seed ^ splitmix64(index));
  const double u1 = (double((h >> 11) & ((1ull << 26) - 1)) + 0.5) / double(1ull << 26);
  const double u2 = double(h & ((1ull << 11) - 1)) / double(1ull << 11);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

// ------------------------------------------------------------------ excavation plan

// Tunnel `t` (0: the first, always along the wall and started in frame 1).
TunnelTruth draw_tunnel(const ExperimentOptions& o, const GranularSample& s, int t,
                        std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Container& c = s.container;
  const double d = o.grain_diameter_mm * 1e-3;
  const double z_floor = c.axis_center[2];
  TunnelTruth tunnel;
  const double scale = std::min(1.0, c.bottom_radius / (6 * d));  // thinner in small samples
  tunnel.radius = d * (0.9 + 0.5 * unit(rng)) * std::max(0.6, scale);
  const bool along_wall = t == 0 || unit(rng) < 0.5;
  const double theta = 2 * std::numbers::pi * unit(rng);
  const double top_radius = frustum_radius(c, s.fill_height);
  const double rho =
      along_wall ? top_radius - tunnel.radius - 0.3 * d : (0.2 + 0.3 * unit(rng)) * top_radius;
  Vec3 p{c.axis_center[0] + rho * std::cos(theta), c.axis_center[1] + rho * std::sin(theta),
         z_floor + s.fill_height};
  tunnel.vertices.push_back(p);
  const double sense = unit(rng) < 0.5 ? -1.0 : 1.0;
  double heading = theta + sense * std::numbers::pi / 2;  // tangential for wall tunnels
  if (!along_wall)
    heading = 2 * std::numbers::pi * unit(rng);
  // Dig down to 50–95 % of the sand depth (at least two segments, at most twelve).
  const double z_min = z_floor + tunnel.radius + 0.2 * d;
  const double z_goal = std::max(z_min, p[2] - (0.5 + 0.45 * unit(rng)) * s.fill_height);
  for (int k = 0; k < 12 && (k < 2 || p[2] > z_goal + 1e-9) && p[2] > z_min + 1e-9; ++k) {
    const double angle = (30.0 + 15.0 * unit(rng)) * std::numbers::pi / 180.0;
    double length = (3.0 + 3.0 * unit(rng)) * d * std::max(0.5, scale);
    length = std::min(length, (p[2] - z_min) / std::sin(angle));
    if (along_wall) {
      const double phi = std::atan2(p[1] - c.axis_center[1], p[0] - c.axis_center[0]);
      heading = phi + sense * std::numbers::pi / 2;
    } else if (k > 0) {
      heading += (unit(rng) - 0.5) * 1.4;
    }
    // Keep the tunnel inside the container at its digging angle: turn away from the
    // wall (the smallest turn that fits), and shorten the segment if no turn does.
    const auto end_at = [&](double h, double l) {
      return Vec3{p[0] + l * std::cos(angle) * std::cos(h),
                  p[1] + l * std::cos(angle) * std::sin(h), p[2] - l * std::sin(angle)};
    };
    const auto fits = [&](const Vec3& e) {
      const double allowed = frustum_radius(c, e[2] - z_floor) - tunnel.radius - 0.3 * d;
      return std::hypot(e[0] - c.axis_center[0], e[1] - c.axis_center[1]) <= allowed;
    };
    Vec3 q = end_at(heading, length);
    for (int shorten = 0; shorten < 6 && !fits(q); ++shorten, length *= 0.6) {
      for (int turn = 1; turn <= 18 && !fits(q); ++turn) {
        for (const double side : {1.0, -1.0}) {
          const Vec3 candidate = end_at(heading + side * turn * std::numbers::pi / 18, length);
          if (fits(candidate)) {
            heading += side * turn * std::numbers::pi / 18;
            q = candidate;
            break;
          }
        }
      }
      if (!fits(q))
        q = end_at(heading, length * 0.6);
    }
    if (!fits(q))
      break;
    const double dx = q[0] - p[0], dy = q[1] - p[1], dz = q[2] - p[2];
    const double seg = std::sqrt(dx * dx + dy * dy + dz * dz);
    if (seg < 1e-6)
      break;
    tunnel.segment_digging_angles.push_back(std::asin(std::clamp(-dz / seg, -1.0, 1.0)));
    tunnel.vertices.push_back(q);
    p = q;
  }
  tunnel.start_frame = t == 0 ? 1 : 1 + static_cast<int>(unit(rng) * std::max(1, o.frames / 3));
  return tunnel;
}

// The share of `tunnel`'s length (sampled every 0.2 mm) whose centreline lies closer to an
// earlier tunnel's than the two radii: there their tubes merge into one excavation.
double shared_fraction(const TunnelTruth& tunnel, const std::vector<TunnelTruth>& earlier) {
  const auto point = [](const Vec3& v) { return Eigen::Vector3d(v[0], v[1], v[2]); };
  const auto distance_to = [&](const TunnelTruth& e, const Eigen::Vector3d& x) {
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t k = 1; k < e.vertices.size(); ++k) {
      const Eigen::Vector3d a = point(e.vertices[k - 1]), b = point(e.vertices[k]);
      const double along = std::clamp((x - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
      best = std::min(best, (a + along * (b - a) - x).norm());
    }
    return best;
  };
  std::size_t samples = 0, shared = 0;
  for (std::size_t k = 1; k < tunnel.vertices.size(); ++k) {
    const Eigen::Vector3d a = point(tunnel.vertices[k - 1]), b = point(tunnel.vertices[k]);
    const auto steps = std::max<std::int64_t>(1, std::llround((b - a).norm() / 2e-4));
    for (std::int64_t i = 0; i < steps; ++i) {
      const Eigen::Vector3d x = a + (double(i) + 0.5) / double(steps) * (b - a);
      ++samples;
      shared += std::any_of(earlier.begin(), earlier.end(),
                            [&](const TunnelTruth& e) {
                              return distance_to(e, x) < e.radius + tunnel.radius;
                            })
                    ? 1
                    : 0;
    }
  }
  return samples > 0 ? double(shared) / double(samples) : 0;
}

// A tunnel may meet or cross the earlier ones, but one that runs inside them for more than
// this share of its length is drawn again (up to `tunnel_draws` times, then left out): in
// the removals the two would be a single tunnel that no detection could tell apart.
// Wall-following tunnels drawn at nearby angles with the same sense used to coincide over
// up to all of their length (demo seeds 6, 7, 8, 10, 14, 15: 50–100 %).
constexpr double max_shared_fraction = 0.4;
constexpr int tunnel_draws = 20;

std::vector<TunnelTruth> plan_tunnels(const ExperimentOptions& o, const GranularSample& s,
                                      std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const int count =
      o.tunnels_min + static_cast<int>(unit(rng) * (o.tunnels_max - o.tunnels_min + 1));
  std::vector<TunnelTruth> tunnels;
  for (int t = 0; t < count; ++t) {
    for (int draw = 0; draw < tunnel_draws; ++draw) {
      TunnelTruth tunnel = draw_tunnel(o, s, t, rng);
      if (tunnel.vertices.size() < 2)
        break;
      if (shared_fraction(tunnel, tunnels) <= max_shared_fraction) {
        tunnels.push_back(std::move(tunnel));
        break;
      }
    }
  }
  return tunnels;
}

// Earliest arc length along the polyline at which a point comes within `radius`, or +inf.
double earliest_reach(const TunnelTruth& t, const Vec3& x) {
  double s_start = 0;
  const double r2 = t.radius * t.radius;
  for (std::size_t k = 1; k < t.vertices.size(); ++k) {
    const Eigen::Vector3d a(t.vertices[k - 1][0], t.vertices[k - 1][1], t.vertices[k - 1][2]);
    const Eigen::Vector3d b(t.vertices[k][0], t.vertices[k][1], t.vertices[k][2]);
    const Eigen::Vector3d p(x[0], x[1], x[2]);
    const double l = (b - a).norm();
    const Eigen::Vector3d u = (b - a) / l;
    const double along = (p - a).dot(u);
    const double h2 = (p - a).squaredNorm() - along * along;
    if (h2 <= r2) {
      const double half = std::sqrt(r2 - h2);
      const double lo = std::max(0.0, along - half), hi = std::min(l, along + half);
      if (lo <= hi)
        return s_start + lo;
    }
    s_start += l;
  }
  return std::numeric_limits<double>::infinity();
}

double dug_length(const TunnelTruth& t, int frame, int last_frame) {
  if (frame < t.start_frame)
    return 0;
  const double progress =
      double(frame - t.start_frame + 1) / double(last_frame - t.start_frame + 1);
  return t.length() * std::min(1.0, progress);
}

// ------------------------------------------------------------------ rendering

struct ScanGeometry {
  Index3 dims{};
  double voxel = 0;  // m
  Vec3 origin{};     // centre of voxel 0 in the scan's own frame (m)
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // scan frame → reference
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  double gain = 1, offset = 0;
  double blur_sigma_voxels = 0.7;
  double noise_sigma = 0;  // grey units
  std::uint64_t noise_seed = 0;
};

// A scan of voxel size `voxel` covering [0, 2·extent]² × [0, top] (m) less half a voxel,
// with the centre of voxel 0 at the frame's origin: the frame a reader of the scan file
// (which stores no origin) puts it in, so that the truth and the project agree.
ScanGeometry scan_grid(double voxel, double extent, double top) {
  ScanGeometry g;
  g.voxel = voxel;
  g.dims = {static_cast<std::int64_t>(std::ceil(2 * extent / voxel)),
            static_cast<std::int64_t>(std::ceil(2 * extent / voxel)),
            static_cast<std::int64_t>(std::ceil(top / voxel))};
  g.origin = {0, 0, 0};
  return g;
}

struct RenderStats {
  std::uint64_t overlapping_voxels = 0;
  std::uint64_t solid_voxels_in_fill = 0, fill_voxels = 0;
  std::unordered_set<std::uint64_t> contacts;  // (min label << 32) | max label
};

// Runs body(k) for k in [0, count) on the machine's cores, in contiguous blocks. Each k
// writes only its own outputs, so the result does not depend on the thread count.
template <typename Body>
void parallel_for(std::int64_t count, Body&& body) {
  const auto workers = static_cast<std::int64_t>(std::max(1u, std::thread::hardware_concurrency()));
  if (workers == 1 || count < 2) {
    for (std::int64_t k = 0; k < count; ++k)
      body(k);
    return;
  }
  std::vector<std::thread> threads;
  const std::int64_t block = (count + workers - 1) / workers;
  for (std::int64_t w = 0; w < workers; ++w) {
    const std::int64_t begin = w * block, end = std::min(count, begin + block);
    if (begin >= end)
      break;
    threads.emplace_back([&body, begin, end] {
      for (std::int64_t k = begin; k < end; ++k)
        body(k);
    });
  }
  for (auto& t : threads)
    t.join();
}

void gaussian_kernel(double sigma, std::vector<float>& kernel) {
  const int radius = std::max(1, static_cast<int>(std::ceil(3 * sigma)));
  kernel.assign(static_cast<std::size_t>(2 * radius + 1), 0.0f);
  double total = 0;
  for (int k = -radius; k <= radius; ++k) {
    total += kernel[static_cast<std::size_t>(k + radius)] =
        static_cast<float>(std::exp(-0.5 * k * k / (sigma * sigma)));
  }
  for (auto& v : kernel)
    v = static_cast<float>(v / total);
}

// Renders the sample's present grains into the scan, slab by slab, writing grey values to
// `writer` and (optionally) labels to `label_sink`.
template <typename LabelSink>
void render_scan(const GranularSample& s, const std::vector<std::uint8_t>& present,
                 const ScanGeometry& g, io::VolumeWriter& writer, LabelSink&& label_sink,
                 RenderStats* stats, Progress progress) {
  const std::int64_t nx = g.dims[0], ny = g.dims[1], nz = g.dims[2];
  const std::int64_t plane = nx * ny;
  std::vector<float> kernel;
  gaussian_kernel(g.blur_sigma_voxels, kernel);
  const int halo = static_cast<int>(kernel.size() / 2);
  const std::int64_t slab = 16;

  // Grains by their lowest slice in this scan.
  const Eigen::Matrix3d to_scan = g.rotation.transpose();
  std::vector<std::array<double, 3>> center_in_scan(s.size());
  std::vector<std::uint32_t> order;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!present[i])
      continue;
    const Eigen::Vector3d c =
        to_scan * (Eigen::Vector3d(s.center[i][0], s.center[i][1], s.center[i][2]) - g.translation);
    center_in_scan[i] = {c.x(), c.y(), c.z()};
    order.push_back(static_cast<std::uint32_t>(i));
  }
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return center_in_scan[a][2] - s.bounding_radius[a] <
           center_in_scan[b][2] - s.bounding_radius[b];
  });

  const std::int64_t buffer_slices = slab + 2 * halo;
  std::vector<float> coverage(static_cast<std::size_t>(buffer_slices * plane));
  std::vector<std::uint32_t> labels(static_cast<std::size_t>(buffer_slices * plane));
  std::vector<float> grey(coverage.size()), scratch(coverage.size());
  std::vector<std::uint16_t> out(static_cast<std::size_t>(plane));
  const Container& c = s.container;
  const double z0 = c.axis_center[2];

  for (std::int64_t zs = 0; zs < nz; zs += slab) {
    progress.check_cancelled();
    progress.update(double(zs) / double(nz));
    const std::int64_t zb = std::max<std::int64_t>(0, zs - halo);
    const std::int64_t ze = std::min<std::int64_t>(nz, zs + slab + halo);
    const std::int64_t slices = ze - zb;
    std::fill(coverage.begin(), coverage.begin() + slices * plane, 0.0f);
    std::fill(labels.begin(), labels.begin() + slices * plane, 0u);
    const double slab_lo = g.origin[2] + double(zb) * g.voxel,
                 slab_hi = g.origin[2] + double(ze - 1) * g.voxel;
    // Grains touching this slab, then voxelised slice by slice in parallel: each slice is
    // written by one thread, visiting the grains in the same order, so the result does
    // not depend on the thread count.
    struct Box {
      std::uint32_t grain;
      std::array<std::int64_t, 3> lo, hi;
    };
    std::vector<Box> boxes;
    for (std::size_t oi = 0; oi < order.size(); ++oi) {
      const std::uint32_t i = order[oi];
      const auto& cs = center_in_scan[i];
      const double br = s.bounding_radius[i] + g.voxel;
      if (cs[2] - br > slab_hi)
        break;  // sorted by bottom: the rest start higher
      if (cs[2] + br < slab_lo)
        continue;
      Box b{i, {}, {}};
      for (int d = 0; d < 3; ++d) {
        b.lo[d] = static_cast<std::int64_t>(std::floor((cs[d] - br - g.origin[d]) / g.voxel));
        b.hi[d] = static_cast<std::int64_t>(std::ceil((cs[d] + br - g.origin[d]) / g.voxel));
      }
      b.lo[0] = std::max<std::int64_t>(b.lo[0], 0),
      b.hi[0] = std::min<std::int64_t>(b.hi[0], nx - 1);
      b.lo[1] = std::max<std::int64_t>(b.lo[1], 0),
      b.hi[1] = std::min<std::int64_t>(b.hi[1], ny - 1);
      b.lo[2] = std::max(b.lo[2], zb), b.hi[2] = std::min(b.hi[2], ze - 1);
      boxes.push_back(b);
    }
    std::vector<std::uint64_t> overlaps(static_cast<std::size_t>(slices), 0);
    parallel_for(slices, [&](std::int64_t slice) {
      const std::int64_t k = zb + slice;
      for (const Box& b : boxes) {
        if (k < b.lo[2] || k > b.hi[2])
          continue;
        const std::uint32_t i = b.grain;
        const auto& cs = center_in_scan[i];
        const double br = s.bounding_radius[i] + g.voxel;
        const double br2 = br * br;
        const auto label = i + 1;
        const double dz = g.origin[2] + double(k) * g.voxel - cs[2];
        for (std::int64_t j = b.lo[1]; j <= b.hi[1]; ++j) {
          const double dy = g.origin[1] + double(j) * g.voxel - cs[1];
          for (std::int64_t ii = b.lo[0]; ii <= b.hi[0]; ++ii) {
            const double dx = g.origin[0] + double(ii) * g.voxel - cs[0];
            if (dx * dx + dy * dy + dz * dz > br2)
              continue;  // outside the enclosing sphere
            const Eigen::Vector3d y(g.origin[0] + double(ii) * g.voxel,
                                    g.origin[1] + double(j) * g.voxel,
                                    g.origin[2] + double(k) * g.voxel);
            const Eigen::Vector3d x = g.rotation * y + g.translation;
            const double d = s.signed_distance(i, {x.x(), x.y(), x.z()}, g.voxel);
            if (d >= g.voxel)
              continue;
            const auto v = static_cast<std::size_t>(slice * plane + j * nx + ii);
            coverage[v] = std::max(coverage[v], static_cast<float>(ramp(d, g.voxel)));
            if (d < 0) {
              if (labels[v] != 0 && k >= zs && k < zs + slab)
                ++overlaps[static_cast<std::size_t>(slice)];
              labels[v] = label;
            }
          }
        }
      }
    });
    if (stats != nullptr) {
      for (const auto o : overlaps)
        stats->overlapping_voxels += o;
    }
    // Background (pore inside the container, plastic wall, air) and grains, as grey values.
    std::vector<std::uint64_t> fill_count(static_cast<std::size_t>(slices), 0),
        solid_count(fill_count);
    const Eigen::Vector3d step_x = g.rotation.col(0) * g.voxel;
    parallel_for(slices, [&](std::int64_t k) {
      for (std::int64_t j = 0; j < ny; ++j) {
        const Eigen::Vector3d y0(g.origin[0], g.origin[1] + double(j) * g.voxel,
                                 g.origin[2] + double(zb + k) * g.voxel);
        Eigen::Vector3d x = g.rotation * y0 + g.translation;
        const bool counted = zb + k >= zs && zb + k < zs + slab;
        for (std::int64_t ii = 0; ii < nx; ++ii, x += step_x) {
          const double z = x.z() - z0;
          const double ex = x.x() - c.axis_center[0], ey = x.y() - c.axis_center[1];
          const double rho = std::sqrt(ex * ex + ey * ey);
          const double R = frustum_radius(c, std::clamp(z, 0.0, c.height));
          const double inside = ramp(std::max({rho - R, -z, z - c.height}), g.voxel);
          const double shell = ramp(
              std::max({rho - R - wall_thickness, -z - wall_thickness, z - c.height}), g.voxel);
          const auto v = static_cast<std::size_t>(k * plane + j * nx + ii);
          const double background =
              inside * pore_grey + (shell - inside) * wall_grey + (1 - shell) * air_grey;
          const double cov = coverage[v];
          grey[v] = static_cast<float>(cov * solid_grey + (1 - cov) * background);
          if (counted && z >= 0 && z <= s.fill_height && rho < R) {
            ++fill_count[static_cast<std::size_t>(k)];
            if (labels[v] != 0)
              ++solid_count[static_cast<std::size_t>(k)];
          }
        }
      }
    });
    if (stats != nullptr) {
      for (std::int64_t k = 0; k < slices; ++k) {
        stats->fill_voxels += fill_count[static_cast<std::size_t>(k)];
        stats->solid_voxels_in_fill += solid_count[static_cast<std::size_t>(k)];
      }
    }
    // Contacts: distinct labels that share a face (within the slab's own slices; the
    // +z neighbour of the last slice lies in the halo).
    if (stats != nullptr) {
      for (std::int64_t z = zs; z < std::min(zs + slab, nz); ++z) {
        const std::int64_t k = z - zb;
        for (std::int64_t j = 0; j < ny; ++j) {
          for (std::int64_t ii = 0; ii < nx; ++ii) {
            const auto v = static_cast<std::size_t>(k * plane + j * nx + ii);
            const std::uint32_t a = labels[v];
            if (a == 0)
              continue;
            const std::uint32_t neighbours[3] = {
                ii + 1 < nx ? labels[v + 1] : 0u,
                j + 1 < ny ? labels[v + static_cast<std::size_t>(nx)] : 0u,
                z + 1 < nz && k + 1 < slices ? labels[v + static_cast<std::size_t>(plane)] : 0u};
            for (const std::uint32_t b : neighbours) {
              if (b != 0 && b != a) {
                stats->contacts.insert((std::uint64_t(std::min(a, b)) << 32) | std::max(a, b));
              }
            }
          }
        }
      }
    }
    // Point-spread function: separable Gaussian in x, y, then z (z uses the halo).
    const int r = halo;
    parallel_for(slices, [&](std::int64_t k) {
      for (std::int64_t j = 0; j < ny; ++j) {
        const float* src = grey.data() + k * plane + j * nx;
        float* dst = scratch.data() + k * plane + j * nx;
        for (std::int64_t ii = 0; ii < nx; ++ii) {
          float acc = 0;
          for (int t = -r; t <= r; ++t)
            acc += kernel[static_cast<std::size_t>(t + r)] *
                   src[std::clamp<std::int64_t>(ii + t, 0, nx - 1)];
          dst[ii] = acc;
        }
      }
      // Rows at a time, so that the inner loop runs along x in memory.
      for (std::int64_t j = 0; j < ny; ++j) {
        float* dst = grey.data() + k * plane + j * nx;
        std::fill(dst, dst + nx, 0.0f);
        for (int t = -r; t <= r; ++t) {
          const float w = kernel[static_cast<std::size_t>(t + r)];
          const float* src =
              scratch.data() + k * plane + std::clamp<std::int64_t>(j + t, 0, ny - 1) * nx;
          for (std::int64_t ii = 0; ii < nx; ++ii)
            dst[ii] += w * src[ii];
        }
      }
    });
    for (std::int64_t z = zs; z < std::min(zs + slab, nz); ++z) {
      parallel_for(ny, [&](std::int64_t j) {
        for (std::int64_t ii = 0; ii < nx; ++ii) {
          const std::int64_t p = j * nx + ii;
          float acc = 0;
          for (int t = -r; t <= r; ++t) {
            const std::int64_t zz = std::clamp<std::int64_t>(z + t, zb, ze - 1);
            acc += kernel[static_cast<std::size_t>(t + r)] *
                   grey[static_cast<std::size_t>((zz - zb) * plane + p)];
          }
          const double noisy =
              acc + g.noise_sigma *
                        counter_normal(g.noise_seed, static_cast<std::uint64_t>(z * plane + p));
          out[static_cast<std::size_t>(p)] = static_cast<std::uint16_t>(
              std::clamp(std::lround(g.gain * noisy + g.offset), 0l, 65535l));
        }
      });
      writer.write_slice(std::as_bytes(std::span(out)));
      label_sink(std::span<const std::uint32_t>(labels).subspan(
                     static_cast<std::size_t>((z - zb) * plane), static_cast<std::size_t>(plane)),
                 z);
    }
  }
  progress.update(1.0);
}

// ------------------------------------------------------------------ truth file

class TruthWriter {
 public:
  TruthWriter(const fs::path& path, const Index3& dims, double voxel)
      : replacement_(path), ctx_{path.string()}, dims_(dims) {
    file_ = io::h5::Handle(
        H5Fcreate(replacement_.temporary().c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT),
        io::h5::close_created_file);
    if (!file_.valid())
      ctx_.fail("cannot be created");
    const hsize_t shape[3] = {hsize_t(dims[2]), hsize_t(dims[1]), hsize_t(dims[0])};
    // One slice per chunk: slices are written whole, so no chunk is ever re-compressed.
    const hsize_t chunk[3] = {1, std::min<hsize_t>(512, shape[1]),
                              std::min<hsize_t>(512, shape[2])};
    io::h5::Handle space(H5Screate_simple(3, shape, nullptr), H5Sclose);
    io::h5::Handle properties(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    H5Pset_chunk(properties.get(), 3, chunk);
    H5Pset_shuffle(properties.get());
    H5Pset_deflate(properties.get(), 1);
    labels_ = io::h5::Handle(H5Dcreate2(file_.get(), "labels", H5T_NATIVE_UINT32, space.get(),
                                        H5P_DEFAULT, properties.get(), H5P_DEFAULT),
                             H5Dclose);
    if (!labels_.valid())
      ctx_.fail("cannot create the labels dataset");
    io::h5::write_attribute(ctx_, labels_.get(), "voxel_size_mm",
                            std::vector<double>{voxel * 1e3, voxel * 1e3, voxel * 1e3});
  }
  void write_labels(std::span<const std::uint32_t> slice, std::int64_t z) {
    io::h5::transfer_slice(ctx_, labels_.get(), H5T_NATIVE_UINT32, dims_[0], dims_[1], z,
                           const_cast<std::uint32_t*>(slice.data()), true);
  }
  void read_labels(std::span<std::uint32_t> slice, std::int64_t z) {
    io::h5::transfer_slice(ctx_, labels_.get(), H5T_NATIVE_UINT32, dims_[0], dims_[1], z,
                           slice.data(), false);
  }
  [[nodiscard]] hid_t file() const { return file_.get(); }
  [[nodiscard]] const io::h5::Context& ctx() const { return ctx_; }
  void commit() {
    if (!labels_.close() || H5Fflush(file_.get(), H5F_SCOPE_GLOBAL) < 0 || !file_.close()) {
      ctx_.fail("cannot finish writing (disk full?)");
    }
    replacement_.commit();
  }

 private:
  io::AtomicReplacement replacement_;
  io::h5::Context ctx_;
  Index3 dims_;
  io::h5::Handle file_, labels_;
};

nlohmann::json options_json(const ExperimentOptions& o) {
  return {{"preset", o.preset},
          {"seed", o.seed},
          {"grains", o.grains},
          {"frames", o.frames},
          {"missing_frames", o.missing_frames},
          {"tunnels_min", o.tunnels_min},
          {"tunnels_max", o.tunnels_max},
          {"grain_diameter_mm", o.grain_diameter_mm},
          {"grain_size_spread", o.grain_size_spread},
          {"packing_fraction", o.packing_fraction},
          {"hr_voxel_mm", o.hr_voxel_mm},
          {"lr_voxel_mm", o.lr_voxel_mm},
          {"frame_interval_minutes", o.frame_interval_minutes},
          {"blur_sigma_voxels", o.blur_sigma_voxels},
          {"noise_fraction", o.noise_fraction},
          {"frame_misalignment_deg", o.frame_misalignment_deg},
          {"frame_misalignment_voxels", o.frame_misalignment_voxels},
          {"inflation", o.shapes.inflation},
          {"elongation", {o.shapes.elongation_min, o.shapes.elongation_max}},
          {"flatness", {o.shapes.flatness_min, o.shapes.flatness_max}},
          {"grey",
           {{"pore", pore_grey}, {"solid", solid_grey}, {"wall", wall_grey}, {"air", air_grey}}}};
}

void validate(const ExperimentOptions& o) {
  auto positive = [](double v, const char* name) {
    if (!(v > 0) || !std::isfinite(v)) {
      throw ParameterError(std::string("synth: ") + name + " is " + std::to_string(v) +
                           ", expected a positive number");
    }
  };
  positive(o.grain_diameter_mm, "grain diameter (mm)");
  positive(o.hr_voxel_mm, "high-resolution voxel size (mm)");
  positive(o.lr_voxel_mm, "low-resolution voxel size (mm)");
  positive(o.packing_fraction, "packing fraction");
  if (o.grains < 2 || o.grains > 2'000'000)
    throw ParameterError("synth: grains must be in [2, 2000000]");
  if (o.frames < 1 || o.frames > 999)
    throw ParameterError("synth: frames must be in [1, 999]");
  if (o.packing_fraction > 0.64)
    throw ParameterError("synth: packing fraction above 0.64 cannot be packed at random");
}

/// What write_experiment writes into its folder, and nothing else.
constexpr std::array<const char*, 4> experiment_entries{"scan-hr.tif", "frames", "truth.h5",
                                                        "removals.csv"};

/// Refuses a folder that holds files synth does not write: replacing it whole would
/// delete them.
void check_replaceable(const fs::path& dir) {
  std::error_code ec;
  if (!fs::exists(dir, ec))
    return;
  if (!fs::is_directory(dir, ec))
    throw ParameterError("synth: --out '" + dir.string() +
                         "' is a file; expected a folder (new, empty or one synth wrote)");
  std::vector<std::string> foreign;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (std::find_if(experiment_entries.begin(), experiment_entries.end(),
                     [&](const char* e) { return name == e; }) == experiment_entries.end())
      foreign.push_back(name);
  }
  if (ec)
    throw FileError("'" + dir.string() + "': cannot read the folder: " + ec.message());
  if (!foreign.empty()) {
    std::sort(foreign.begin(), foreign.end());
    std::string list;
    for (std::size_t k = 0; k < std::min<std::size_t>(3, foreign.size()); ++k)
      list += (k ? ", " : "") + foreign[k];
    if (foreign.size() > 3)
      list += " and " + std::to_string(foreign.size() - 3) + " more";
    throw ParameterError("synth: --out '" + dir.string() + "' holds files synth does not write (" +
                         list +
                         "); the experiment replaces its folder whole, so give a new or empty "
                         "folder, or one synth wrote");
  }
}

ExperimentSummary write_experiment_into(const ExperimentOptions& o, const fs::path& dir,
                                        Progress progress);

}  // namespace

ExperimentSummary write_experiment(const ExperimentOptions& o, const fs::path& dir,
                                   Progress progress) {
  validate(o);
  check_replaceable(dir);
  // Written into a temporary folder and put in place whole: a cancel, a failure or a kill
  // leaves the folder as it was, never a scan of one seed beside the truth of another.
  io::AtomicFolder folder(dir);
  ExperimentSummary summary = write_experiment_into(o, folder.temporary(), progress);
  folder.commit();
  return summary;
}

namespace {

ExperimentSummary write_experiment_into(const ExperimentOptions& o, const fs::path& dir,
                                        Progress progress) {
  const auto started = std::chrono::steady_clock::now();
  std::error_code ec;
  fs::create_directories(dir / "frames", ec);
  if (ec)
    throw FileError("'" + dir.string() + "': cannot create the output folder: " + ec.message());
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> size(1.0, o.grain_size_spread);
  std::uniform_real_distribution<double> unit(0.0, 1.0);

  // Grain sizes, then a container of the paper's proportions that they fill to 80 %.
  const double r_mean = o.grain_diameter_mm * 1e-3 / 2;
  std::vector<double> radii(static_cast<std::size_t>(o.grains));
  double solid = 0;
  for (auto& r : radii) {
    r = r_mean * std::clamp(size(rng), 0.8, 1.2);
    solid += 4.0 / 3.0 * std::numbers::pi * r * r * r;
  }
  Container c;
  {
    const double unit_volume =
        frustum_volume({{0, 0, 0}, bottom_ratio, top_ratio, 1.0}, fill_ratio);
    c.height = std::cbrt(solid / o.packing_fraction / unit_volume);
    c.bottom_radius = bottom_ratio * c.height;
    c.top_radius = top_ratio * c.height;
  }
  const double margin = 1e-3;
  const double extent = c.top_radius + wall_thickness + margin;
  c.axis_center = {extent, extent, wall_thickness + margin};
  const double fill_height = fill_ratio * c.height;

  const PackingResult packing =
      pack_spheres(c, fill_height, radii, o.seed, progress.sub_range(0.0, 0.2));
  const GranularSample sample =
      make_granular_sample(c, fill_height, packing.centers, packing.radii, o.shapes, o.seed);

  // The excavation: frames scanned, tunnels, and when each grain goes.
  std::vector<int> frames;
  for (int f = 1; f <= o.frames; ++f) {
    if (std::find(o.missing_frames.begin(), o.missing_frames.end(), f) == o.missing_frames.end())
      frames.push_back(f);
  }
  const std::vector<TunnelTruth> tunnels = plan_tunnels(o, sample, rng);
  std::vector<std::int32_t> removal(sample.size(), -1);
  for (std::size_t g = 0; g < sample.size(); ++g) {
    for (const TunnelTruth& t : tunnels) {
      const double reach = earliest_reach(t, sample.center[g]);
      if (!std::isfinite(reach))
        continue;
      for (const int f : frames) {
        if (dug_length(t, f, o.frames) >= reach) {
          if (removal[g] < 0 || f < removal[g])
            removal[g] = f;
          break;
        }
      }
    }
  }

  ExperimentSummary summary;
  summary.grains = sample.size();
  summary.sphere_packing_fraction = packing.solid_fraction;
  summary.tunnels = tunnels.size();
  summary.frame_indices = frames;
  for (auto r : removal)
    summary.removed_grains += r >= 0 ? 1 : 0;

  // High-resolution scan and truth labels.
  const double hr = o.hr_voxel_mm * 1e-3;
  const double top = c.axis_center[2] + fill_height + 2e-3;
  ScanGeometry hr_scan = scan_grid(hr, extent, top);
  hr_scan.blur_sigma_voxels = o.blur_sigma_voxels;
  hr_scan.noise_sigma = o.noise_fraction * (solid_grey - pore_grey);
  hr_scan.noise_seed = splitmix64(o.seed ^ 0x4852);
  summary.hr_dims = hr_scan.dims;

  io::VolumeInfo hr_info;
  hr_info.dims = hr_scan.dims;
  hr_info.type = VoxelType::uint16;
  hr_info.spacing = Vec3{hr, hr, hr};
  TruthWriter truth(dir / "truth.h5", hr_scan.dims, hr);
  segment::LabelStatistics statistics(hr_scan.dims, {hr, hr, hr}, hr_scan.origin, 2650.0);
  RenderStats stats;
  {
    auto writer = io::create_volume(dir / "scan-hr.tif", hr_info);
    const std::vector<std::uint8_t> all(sample.size(), 1);
    Progress p = progress.sub_range(0.2, 0.6);
    p.begin_step("high-resolution scan");
    render_scan(
        sample, all, hr_scan, *writer,
        [&](std::span<const std::uint32_t> slice, std::int64_t z) {
          truth.write_labels(slice, z);
          statistics.add_moments(slice, z);
        },
        &stats, p);
    writer->finish();
  }
  statistics.finish_moments();
  {
    std::vector<std::uint32_t> slice(static_cast<std::size_t>(hr_scan.dims[0] * hr_scan.dims[1]));
    for (std::int64_t z = 0; z < hr_scan.dims[2]; ++z) {
      truth.read_labels(slice, z);
      statistics.add_radii(slice, z);
    }
  }
  GrainTable table = statistics.table();
  summary.overlapping_voxels = stats.overlapping_voxels;
  summary.solid_fraction =
      stats.fill_voxels > 0 ? double(stats.solid_voxels_in_fill) / double(stats.fill_voxels) : 0;
  std::vector<std::int32_t> coordination(sample.size() + 1, 0);
  for (const std::uint64_t pair : stats.contacts) {
    ++coordination[pair >> 32];
    ++coordination[pair & 0xFFFFFFFFu];
  }
  double coordination_sum = 0;
  for (std::size_t r = 0; r < table.size(); ++r)
    coordination_sum += coordination[table.id[r]];
  summary.mean_coordination = table.size() > 0 ? coordination_sum / double(table.size()) : 0;

  // Low-resolution frames, each slightly misaligned and with its own brightness/contrast.
  const double lr = o.lr_voxel_mm * 1e-3;
  std::vector<RigidTransform> to_reference;
  std::vector<double> gains, offsets;
  for (std::size_t fi = 0; fi < frames.size(); ++fi) {
    const int f = frames[fi];
    ScanGeometry scan = scan_grid(lr, extent, top);
    const Eigen::Vector3d axis =
        Eigen::Vector3d(unit(rng) - 0.5, unit(rng) - 0.5, unit(rng) - 0.5).normalized();
    const double angle = o.frame_misalignment_deg * std::numbers::pi / 180.0 * unit(rng);
    // Rotate about the sample's centre, then shift.
    const Eigen::Vector3d centre(extent, extent, top / 2);
    scan.rotation = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
    scan.translation = centre - scan.rotation * centre +
                       o.frame_misalignment_voxels * lr *
                           Eigen::Vector3d(2 * unit(rng) - 1, 2 * unit(rng) - 1, 2 * unit(rng) - 1);
    scan.gain = 0.92 + 0.16 * unit(rng);
    scan.offset = (unit(rng) - 0.5) * 0.1 * (solid_grey - pore_grey);
    scan.blur_sigma_voxels = o.blur_sigma_voxels;
    scan.noise_sigma = o.noise_fraction * (solid_grey - pore_grey);
    scan.noise_seed = splitmix64(o.seed ^ (0x4C52ull << 16) ^ static_cast<std::uint64_t>(f));
    summary.lr_dims = scan.dims;
    const Eigen::Quaterniond q(scan.rotation);
    to_reference.push_back({{q.w(), q.x(), q.y(), q.z()},
                            {scan.translation.x(), scan.translation.y(), scan.translation.z()}});
    gains.push_back(scan.gain);
    offsets.push_back(scan.offset);
    std::vector<std::uint8_t> present(sample.size());
    for (std::size_t g = 0; g < sample.size(); ++g)
      present[g] = removal[g] < 0 || f < removal[g];
    io::VolumeInfo info;
    info.dims = scan.dims;
    info.type = VoxelType::uint16;
    info.spacing = Vec3{lr, lr, lr};
    char name[32];
    std::snprintf(name, sizeof name, "frame-%03d.tif", f);
    auto writer = io::create_volume(dir / "frames" / name, info);
    Progress p = progress.sub_range(0.6 + 0.38 * double(fi) / double(frames.size()),
                                    0.6 + 0.38 * double(fi + 1) / double(frames.size()));
    p.begin_step("frame " + std::to_string(f));
    render_scan(
        sample, present, scan, *writer, [](std::span<const std::uint32_t>, std::int64_t) {},
        nullptr, p);
    writer->finish();
  }

  // The rest of the truth.
  const io::h5::Context& ctx = truth.ctx();
  const hid_t f = truth.file();
  io::h5::write_attribute(ctx, f, "format", std::string("burrow-truth"));
  io::h5::write_attribute(ctx, f, "schema_version", std::int64_t{1});
  io::h5::write_attribute(ctx, f, "software_version", std::string(version_string));
  io::h5::write_attribute(ctx, f, "generator_json", options_json(o).dump());
  io::h5::write_attribute(ctx, f, "fill_height_m", fill_height);
  io::h5::write_attribute(ctx, f, "hr_voxel_m", hr);
  io::h5::write_attribute(ctx, f, "lr_voxel_m", lr);
  io::write_container(ctx, f, c);
  for (std::size_t r = 0; r < table.size(); ++r)
    table.coordination[r] = static_cast<std::uint32_t>(coordination[table.id[r]]);
  io::write_grains(ctx, f, table);
  {
    io::h5::Handle grains(H5Gopen2(f, "grains", H5P_DEFAULT), H5Gclose);
    std::vector<std::int32_t> removal_rows(table.size());
    std::vector<Vec3> axes(table.size());
    for (std::size_t r = 0; r < table.size(); ++r) {
      removal_rows[r] = removal[table.id[r] - 1];
      axes[r] = sample.semi_axes[table.id[r] - 1];
    }
    io::h5::write(ctx, grains.get(), "removal_frame", removal_rows);
    io::h5::write(ctx, grains.get(), "semi_axes_m", axes);
    // The same removals in the import format, so that the tunnel stage can be run and
    // evaluated on the truth alone (`tunnels --removed`), apart from segmentation and
    // tracking.
    io::RemovalData removals;
    removals.id.assign(table.id.begin(), table.id.end());
    removals.centroid.assign(table.centroid.begin(), table.centroid.end());
    removals.removal_frame = removal_rows;
    io::write_removal_csv(removals, dir / "removals.csv", hr);
  }
  {
    io::h5::Handle group = io::h5::create_group(ctx, f, "frames");
    std::vector<std::int32_t> indices(frames.begin(), frames.end());
    std::vector<double> minutes;
    std::vector<Quat> rotations;
    std::vector<Vec3> translations;
    for (std::size_t k = 0; k < frames.size(); ++k) {
      minutes.push_back(frames[k] * o.frame_interval_minutes);
      rotations.push_back(to_reference[k].rotation);
      translations.push_back(to_reference[k].translation);
    }
    io::h5::write(ctx, group.get(), "frame_indices", indices);
    io::h5::write(ctx, group.get(), "time_minutes", minutes);
    io::h5::write(ctx, group.get(), "to_reference_rotation", rotations);
    io::h5::write(ctx, group.get(), "to_reference_translation_m", translations);
    io::h5::write(ctx, group.get(), "gain", gains);
    io::h5::write(ctx, group.get(), "offset", offsets);
  }
  {
    io::h5::Handle group = io::h5::create_group(ctx, f, "tunnels");
    for (std::size_t t = 0; t < tunnels.size(); ++t) {
      char name[24];
      std::snprintf(name, sizeof name, "%04zu", t);
      io::h5::Handle g = io::h5::create_group(ctx, group.get(), name);
      io::h5::write(ctx, g.get(), "vertices_m", tunnels[t].vertices);
      io::h5::write(ctx, g.get(), "segment_digging_angles_rad", tunnels[t].segment_digging_angles);
      io::h5::write_attribute(ctx, g.get(), "radius_m", tunnels[t].radius);
      io::h5::write_attribute(ctx, g.get(), "start_frame", std::int64_t{tunnels[t].start_frame});
    }
  }
  truth.commit();
  summary.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  progress.update(1.0);
  return summary;
}

}  // namespace

ExperimentTruth read_truth(const fs::path& path) {
  const io::h5::Context ctx{path.string()};
  io::h5::QuietErrors quiet;
  std::error_code ec;
  if (!fs::exists(path, ec))
    throw FileError("'" + path.string() + "': no such file");
  if (H5Fis_hdf5(path.c_str()) <= 0) {
    H5Eclear2(H5E_DEFAULT);
    throw FileError("'" + path.string() + "': not a truth file (not HDF5)");
  }
  io::h5::Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!file.valid())
    ctx.fail("cannot be opened (truncated or damaged?)");
  const hid_t f = file.get();
  if (!io::h5::has_attribute(f, "format") ||
      io::h5::read_string_attribute(ctx, f, "format") != "burrow-truth") {
    ctx.fail("is not a Burrow truth file (no format = \"burrow-truth\")");
  }
  ExperimentTruth t;
  t.container = io::read_container(ctx, f);
  t.fill_height = io::h5::read_double_attribute(ctx, f, "fill_height_m");
  t.hr_voxel = io::h5::read_double_attribute(ctx, f, "hr_voxel_m");
  t.lr_voxel = io::h5::read_double_attribute(ctx, f, "lr_voxel_m");
  t.generator_json = io::h5::read_string_attribute(ctx, f, "generator_json");
  t.grains = io::read_grains(ctx, f);
  {
    auto g = io::h5::open_group(ctx, f, "grains");
    t.removal_frame = io::h5::read<std::int32_t>(ctx, g->get(), "removal_frame");
    t.semi_axes = io::h5::read<Vec3>(ctx, g->get(), "semi_axes_m");
    if (t.removal_frame.size() != t.grains.size())
      ctx.fail("/grains/removal_frame has the wrong length");
  }
  if (auto g = io::h5::open_group(ctx, f, "frames")) {
    t.frame_indices = io::h5::read<std::int32_t>(ctx, g->get(), "frame_indices");
    const auto rotations = io::h5::read<Quat>(ctx, g->get(), "to_reference_rotation");
    const auto translations = io::h5::read<Vec3>(ctx, g->get(), "to_reference_translation_m");
    for (std::size_t k = 0; k < rotations.size() && k < translations.size(); ++k) {
      t.frame_to_reference.push_back({rotations[k], translations[k]});
    }
  }
  if (auto group = io::h5::open_group(ctx, f, "tunnels")) {
    for (const auto& name : io::h5::member_names(ctx, group->get())) {
      auto g = io::h5::open_group(ctx, group->get(), name);
      TunnelTruth tunnel;
      tunnel.vertices = io::h5::read<Vec3>(ctx, g->get(), "vertices_m");
      tunnel.segment_digging_angles =
          io::h5::read<double>(ctx, g->get(), "segment_digging_angles_rad");
      tunnel.radius = io::h5::read_double_attribute(ctx, g->get(), "radius_m");
      tunnel.start_frame =
          static_cast<int>(io::h5::read_int_attribute(ctx, g->get(), "start_frame"));
      t.tunnels.push_back(std::move(tunnel));
    }
  }
  return t;
}

}  // namespace burrow::synth
