#include "burrow/segment/denoise.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "burrow/error.h"
#include "parallel.h"

namespace burrow::segment {

namespace {

// exp(−t) for t ≥ 0 by linear interpolation in a table; 0 beyond t = 12 (e⁻¹² ≈ 6·10⁻⁶).
// The weights are evaluated once per voxel and candidate, where std::exp would dominate.
class NegativeExp {
 public:
  NegativeExp() {
    for (int i = 0; i < size + 2; ++i)
      table_[static_cast<std::size_t>(i)] = static_cast<float>(std::exp(-double(i) * limit / size));
  }
  [[nodiscard]] float operator()(float t) const {
    if (!(t < limit))
      return 0;
    const float x = t * (float(size) / limit);
    const auto i = static_cast<std::size_t>(x);
    const float f = x - float(i);
    return table_[i] + f * (table_[i + 1] - table_[i]);
  }

 private:
  static constexpr int size = 2048;
  static constexpr float limit = 12;
  std::array<float, size + 2> table_{};
};

// Writes `value` as a voxel of `type`: rounded and clamped for the integer types.
void store(Volume& volume, std::size_t index, float value) {
  const auto clamp_round = [&](double top) {
    return std::clamp(std::nearbyint(double(value)), 0.0, top);
  };
  switch (volume.type) {
    case VoxelType::uint8:
      volume.as<std::uint8_t>()[index] = static_cast<std::uint8_t>(clamp_round(255));
      break;
    case VoxelType::uint16:
      volume.as<std::uint16_t>()[index] = static_cast<std::uint16_t>(clamp_round(65535));
      break;
    case VoxelType::uint32:
      volume.as<std::uint32_t>()[index] = static_cast<std::uint32_t>(clamp_round(4294967295.0));
      break;
    case VoxelType::float32:
      volume.as<float>()[index] = value;
      break;
  }
}

}  // namespace

double estimate_noise_sigma(const Volume& scan) {
  if (!scan.in_memory())
    throw FileError("'" + scan.source_path + "': the scan is not in memory");
  const std::int64_t nx = scan.dims[0], ny = scan.dims[1], nz = scan.dims[2];
  if (nx < 3 || ny < 3 || nz < 1) {
    throw FileError("'" + scan.source_path + "': " + std::to_string(nx) + "x" + std::to_string(ny) +
                    " slices are too small to estimate the noise; expected "
                    "at least 3x3");
  }
  // Immerkær's kernel [1 −2 1; −2 4 −2; 1 −2 1] cancels planes and is blind to smooth grey
  // ramps; on Gaussian noise of σ its response has σ·√36. Its median absolute value ignores
  // the edges of the grains, which are a minority of the voxels.
  std::vector<float> responses;
  const std::int64_t step = nz >= 16 ? 8 : 1;
  for (std::int64_t k = nz >= 16 ? step / 2 : 0; k < nz; k += step)
    for (std::int64_t j = 1; j + 1 < ny; j += 2)
      for (std::int64_t i = 1; i + 1 < nx; i += 2) {
        const auto at = [&](std::int64_t a, std::int64_t b) {
          return scan.value(static_cast<std::size_t>((k * ny + b) * nx + a));
        };
        const double v = at(i - 1, j - 1) - 2 * at(i, j - 1) + at(i + 1, j - 1) - 2 * at(i - 1, j) +
                         4 * at(i, j) - 2 * at(i + 1, j) + at(i - 1, j + 1) - 2 * at(i, j + 1) +
                         at(i + 1, j + 1);
        responses.push_back(static_cast<float>(std::abs(v)));
      }
  const auto middle = responses.begin() + static_cast<std::ptrdiff_t>(responses.size() / 2);
  std::nth_element(responses.begin(), middle, responses.end());
  constexpr double median_of_unit_normal = 0.674489750196082;
  return double(*middle) / (median_of_unit_normal * 6.0);
}

NonLocalMeansResult non_local_means(const Volume& scan, const NonLocalMeansOptions& o,
                                    Progress progress) {
  const auto refuse = [](const std::string& what, double value, const std::string& expected) {
    throw ParameterError("non-local means: " + what + " = " + std::to_string(value) +
                         "; expected " + expected);
  };
  if (o.patch_radius < 0 || o.patch_radius > 10)
    refuse("patch radius", double(o.patch_radius), "0 to 10 voxels");
  if (o.search_radius < 1 || o.search_radius > 50)
    refuse("search radius", double(o.search_radius), "1 to 50 voxels");
  if (!(o.strength > 0) || !std::isfinite(o.strength))
    refuse("strength", o.strength, "a positive number");
  if (!(o.noise_sigma >= 0) || !std::isfinite(o.noise_sigma))
    refuse("noise sigma", o.noise_sigma, "0 (estimate it) or a positive grey value");
  if (o.slab_slices < 1)
    refuse("slab slices", double(o.slab_slices), "at least 1");
  if (!scan.in_memory())
    throw FileError("'" + scan.source_path + "': the scan is not in memory");

  progress.begin_step("non-local means");
  NonLocalMeansResult result;
  result.noise_sigma = o.noise_sigma > 0 ? o.noise_sigma : estimate_noise_sigma(scan);
  result.h = o.strength * result.noise_sigma;
  result.denoised = scan;
  if (!(result.h > 0))
    return result;  // a noise-free scan: nothing to remove

  const std::int64_t nx = scan.dims[0], ny = scan.dims[1], nz = scan.dims[2];
  const std::int64_t r = o.patch_radius, s = o.search_radius, halo = r + s;
  const std::int64_t slab = std::min(o.slab_slices, nz);
  // The slab's voxels with a halo on every side (faces repeated), and the squared patch
  // differences for one candidate offset, summed along x, then y, then z: direct sums of
  // 2r + 1 terms, so every voxel's arithmetic is the same whatever the slab and threads.
  const std::int64_t px = nx + 2 * halo, py = ny + 2 * halo, pz = slab + 2 * halo;
  const std::int64_t rx = nx + 2 * r, ry = ny + 2 * r, rz = slab + 2 * r;
  std::vector<float> u(static_cast<std::size_t>(px * py * pz));
  std::vector<float> sum_x(static_cast<std::size_t>(nx * ry * rz));
  std::vector<float> sum_y(static_cast<std::size_t>(nx * ny * rz));
  std::vector<float> num(static_cast<std::size_t>(nx * ny * slab));
  std::vector<float> den(num.size()), best(num.size());
  const NegativeExp negative_exp;
  // One row of squared differences per thread, reused for every offset and slab.
  tbb::enumerable_thread_specific<std::vector<float>> row_scratch;
  const auto patch_voxels = static_cast<float>((2 * r + 1) * (2 * r + 1) * (2 * r + 1));
  const auto noise_floor = static_cast<float>(2 * result.noise_sigma * result.noise_sigma);
  const auto inverse_h2 = static_cast<float>(1 / (result.h * result.h));
  const std::int64_t offsets = (2 * s + 1) * (2 * s + 1) * (2 * s + 1) - 1;
  const std::int64_t slabs = (nz + slab - 1) / slab;

  for (std::int64_t z0 = 0, slab_index = 0; z0 < nz; z0 += slab, ++slab_index) {
    const std::int64_t slices = std::min(slab, nz - z0);
    parallel::for_each(std::int64_t{0}, pz, [&](std::int64_t c) {
      const std::int64_t z = std::clamp<std::int64_t>(z0 - halo + c, 0, nz - 1);
      for (std::int64_t b = 0; b < py; ++b) {
        const std::int64_t y = std::clamp<std::int64_t>(b - halo, 0, ny - 1);
        float* row = u.data() + (c * py + b) * px;
        const std::size_t base = static_cast<std::size_t>((z * ny + y) * nx);
        for (std::int64_t a = 0; a < px; ++a)
          row[a] = static_cast<float>(scan.value(
              base + static_cast<std::size_t>(std::clamp<std::int64_t>(a - halo, 0, nx - 1))));
      }
    });
    std::fill(num.begin(), num.end(), 0.0f);
    std::fill(den.begin(), den.end(), 0.0f);
    std::fill(best.begin(), best.end(), 0.0f);
    std::int64_t done = 0;
    for (std::int64_t dz = -s; dz <= s; ++dz)
      for (std::int64_t dy = -s; dy <= s; ++dy)
        for (std::int64_t dx = -s; dx <= s; ++dx) {
          if (dx == 0 && dy == 0 && dz == 0)
            continue;
          const std::int64_t shift = (dz * py + dy) * px + dx;
          // Squared differences along each row of the region the patches cover, summed in x.
          parallel::for_each(tbb::blocked_range<std::int64_t>(0, rz), [&](const auto& range) {
            std::vector<float>& squared = row_scratch.local();
            squared.resize(static_cast<std::size_t>(rx));
            for (std::int64_t c = range.begin(); c < range.end(); ++c)
              for (std::int64_t b = 0; b < ry; ++b) {
                const float* centre = u.data() + ((c + s) * py + (b + s)) * px + s;
                const float* other = centre + shift;
                for (std::int64_t a = 0; a < rx; ++a) {
                  const float d = centre[a] - other[a];
                  squared[static_cast<std::size_t>(a)] = d * d;
                }
                float* out = sum_x.data() + (c * ry + b) * nx;
                for (std::int64_t i = 0; i < nx; ++i) {
                  float total = 0;
                  for (std::int64_t t = 0; t <= 2 * r; ++t)
                    total += squared[static_cast<std::size_t>(i + t)];
                  out[i] = total;
                }
              }
          });
          parallel::for_each(std::int64_t{0}, rz, [&](std::int64_t c) {
            for (std::int64_t j = 0; j < ny; ++j) {
              float* out = sum_y.data() + (c * ny + j) * nx;
              const float* in = sum_x.data() + (c * ry + j) * nx;
              for (std::int64_t i = 0; i < nx; ++i) {
                float total = 0;
                for (std::int64_t t = 0; t <= 2 * r; ++t)
                  total += in[t * nx + i];
                out[i] = total;
              }
            }
          });
          parallel::for_each(std::int64_t{0}, slices, [&](std::int64_t k) {
            for (std::int64_t j = 0; j < ny; ++j) {
              const float* in = sum_y.data() + (k * ny + j) * nx;
              const float* candidate =
                  u.data() + ((k + halo) * py + (j + halo)) * px + halo + shift;
              const std::size_t row = static_cast<std::size_t>((k * ny + j) * nx);
              for (std::int64_t i = 0; i < nx; ++i) {
                float total = 0;
                for (std::int64_t t = 0; t <= 2 * r; ++t)
                  total += in[t * nx * ny + i];
                const float excess = std::max(total / patch_voxels - noise_floor, 0.0f);
                const float w = negative_exp(excess * inverse_h2);
                const std::size_t q = row + static_cast<std::size_t>(i);
                num[q] += w * candidate[i];
                den[q] += w;
                best[q] = std::max(best[q], w);
              }
            }
          });
          ++done;
          progress.update((double(slab_index) + double(done) / double(offsets)) / double(slabs));
          progress.check_cancelled();
        }
    parallel::for_each(std::int64_t{0}, slices, [&](std::int64_t k) {
      for (std::int64_t j = 0; j < ny; ++j) {
        const float* centre = u.data() + ((k + halo) * py + (j + halo)) * px + halo;
        const std::size_t row = static_cast<std::size_t>((k * ny + j) * nx);
        for (std::int64_t i = 0; i < nx; ++i) {
          const std::size_t q = row + static_cast<std::size_t>(i);
          const float weight = den[q] + best[q];
          const float value = weight > 0 ? (num[q] + best[q] * centre[i]) / weight : centre[i];
          store(result.denoised, static_cast<std::size_t>(z0 * ny * nx) + q, value);
        }
      }
    });
  }
  return result;
}

}  // namespace burrow::segment
