#include "burrow/segment/porosity.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "burrow/error.h"
#include "burrow/io/scan_slabs.h"
#include "container_test.h"
#include "parallel.h"

namespace burrow::segment {

PorosityField measure_porosity(const Volume& scan, const GreyPeaks& peaks,
                               const Container& container, double window_m, Progress progress) {
  if (!(window_m > 0) || !std::isfinite(window_m))
    throw ParameterError("porosity: window of " + std::to_string(window_m * 1e3) +
                         " mm; expected a positive size (segmentation.porosity_window_mm)");
  if (!(peaks.solid > peaks.pore))
    throw ParameterError("porosity: solid peak " + std::to_string(peaks.solid) +
                         " not above the pore peak " + std::to_string(peaks.pore));
  progress.begin_step("porosity");
  const Index3& n = scan.dims;
  const auto plane = static_cast<std::size_t>(n[0] * n[1]);
  // Tested voxel by voxel, not as a mask of the scan (a byte a voxel, 1.9 GB at the paper's
  // scale).
  const ContainerTest inside(scan, container, scan.spacing[0]);
  const double range = peaks.solid - peaks.pore;
  // Not clamped voxel by voxel: noise beyond the peaks would then bias every mean; the
  // windows are clamped instead.
  const auto pore_of = [&](double grey) { return (peaks.solid - grey) / range; };

  // The sand's surface: per slice, the solid fraction of the counted voxels; the highest
  // slice that holds at least half the median fraction of the slices below it.
  std::vector<double> solid_fraction(static_cast<std::size_t>(n[2]), 0);
  io::for_each_slab(scan, io::pass_slab_slices(scan),
                    [&](const io::SlabView& slab, std::int64_t z_begin, std::int64_t z_end) {
                      progress.check_cancelled();
                      parallel::for_each(z_begin, z_end, [&](std::int64_t k) {
                        double solid = 0;
                        std::size_t voxels = 0;
                        std::size_t index = static_cast<std::size_t>(k) * plane;
                        for (std::int64_t j = 0; j < n[1]; ++j)
                          for (std::int64_t i = 0; i < n[0]; ++i, ++index)
                            if (inside.inside(i, j, k)) {
                              solid += 1 - pore_of(slab.value(index));
                              ++voxels;
                            }
                        solid_fraction[static_cast<std::size_t>(k)] =
                            voxels > 0 ? solid / double(voxels) : 0;
                      });
                      progress.update(0.4 * double(z_end) / double(n[2]));
                    });
  progress.update(0.4);
  std::vector<double> sorted(solid_fraction);
  std::sort(sorted.begin(), sorted.end());
  // The median over the slices that hold sand at all (a scan may have air above and below).
  const auto first = std::find_if(sorted.begin(), sorted.end(), [](double f) { return f > 0.05; });
  if (first == sorted.end())
    throw FileError("'" + scan.source_path +
                    "': no slice is more than 5 % solid; no sand to measure");
  const double median = *(first + (sorted.end() - first) / 2);
  std::int64_t top = -1;
  for (std::int64_t k = 0; k < n[2]; ++k)
    if (solid_fraction[static_cast<std::size_t>(k)] >= 0.5 * median)
      top = k;

  PorosityField f;
  f.window = window_m;
  f.sand_top_z = scan.origin[2] + (double(top) + 0.5) * scan.spacing[2];
  // Windows of whole voxels (at least one), tiling the scan from voxel 0.
  Index3 w{};
  for (int a = 0; a < 3; ++a) {
    w[a] = std::max<std::int64_t>(1, std::llround(window_m / scan.spacing[a]));
    f.step[a] = double(w[a]) * scan.spacing[a];
    f.dims[a] = (n[a] + w[a] - 1) / w[a];
    f.origin[a] = scan.origin[a] + 0.5 * double(w[a] - 1) * scan.spacing[a];
  }
  f.porosity.assign(static_cast<std::size_t>(f.dims[0] * f.dims[1] * f.dims[2]),
                    std::numeric_limits<float>::quiet_NaN());
  std::vector<double> slab_pore(static_cast<std::size_t>(f.dims[2]), 0);
  std::vector<std::size_t> slab_voxels(static_cast<std::size_t>(f.dims[2]), 0);
  // A layer of windows at a time (its slices read once), its rows of windows in parallel,
  // summed in row order so that the bulk value does not depend on the threads.
  io::ScanSlabs slabs(scan);
  std::vector<double> row_pore(static_cast<std::size_t>(f.dims[1]));
  std::vector<std::size_t> row_voxels(static_cast<std::size_t>(f.dims[1]));
  for (std::int64_t wk = 0; wk < f.dims[2]; ++wk) {
    progress.check_cancelled();
    const std::int64_t k_begin = wk * w[2], k_end = std::min(n[2], (wk + 1) * w[2]);
    const io::SlabView slab = slabs.slices(k_begin, k_end);
    parallel::for_each(std::int64_t{0}, f.dims[1], [&](std::int64_t wj) {
      double row = 0;
      std::size_t row_counted = 0;
      for (std::int64_t wi = 0; wi < f.dims[0]; ++wi) {
        double pore = 0;
        std::size_t voxels = 0, all = 0;
        for (std::int64_t k = k_begin; k < k_end; ++k)
          for (std::int64_t j = wj * w[1]; j < std::min(n[1], (wj + 1) * w[1]); ++j)
            for (std::int64_t i = wi * w[0]; i < std::min(n[0], (wi + 1) * w[0]); ++i) {
              ++all;
              const auto v = static_cast<std::size_t>(i) + static_cast<std::size_t>(j * n[0]) +
                             static_cast<std::size_t>(k) * plane;
              if (k > top || !inside.inside(i, j, k))
                continue;
              pore += pore_of(slab.value(v));
              ++voxels;
            }
        row += pore;
        row_counted += voxels;
        if (2 * voxels >= all && voxels > 0)
          f.porosity[static_cast<std::size_t>(wi + f.dims[0] * (wj + f.dims[1] * wk))] =
              static_cast<float>(std::clamp(pore / double(voxels), 0.0, 1.0));
      }
      row_pore[static_cast<std::size_t>(wj)] = row;
      row_voxels[static_cast<std::size_t>(wj)] = row_counted;
    });
    for (std::int64_t wj = 0; wj < f.dims[1]; ++wj) {
      slab_pore[static_cast<std::size_t>(wk)] += row_pore[static_cast<std::size_t>(wj)];
      slab_voxels[static_cast<std::size_t>(wk)] += row_voxels[static_cast<std::size_t>(wj)];
    }
    progress.update(0.4 + 0.6 * double(wk + 1) / double(f.dims[2]));
  }
  double pore = 0;
  std::size_t voxels = 0;
  for (std::size_t k = 0; k < slab_pore.size(); ++k) {  // in slab order: deterministic
    pore += slab_pore[k];
    voxels += slab_voxels[k];
  }
  f.bulk = voxels > 0 ? std::clamp(pore / double(voxels), 0.0, 1.0)
                      : std::numeric_limits<double>::quiet_NaN();
  progress.update(1);
  return f;
}

}  // namespace burrow::segment
