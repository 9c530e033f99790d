#pragma once
// Non-local means denoising of a scan before its segmentation (notes/science.md §1: the
// paper denoised its scans with non-local means, as spam does).

#include <cstdint>

#include "burrow/model/volume.h"
#include "burrow/progress.h"

namespace burrow::segment {

struct NonLocalMeansOptions {
  std::int64_t patch_radius = 1;   ///< voxels: patches of (2r + 1)³ voxels are compared
  std::int64_t search_radius = 2;  ///< voxels: candidates lie in a (2s + 1)³ window
  double strength = 1.0;           ///< h of the weights, in units of the noise's σ
  double noise_sigma = 0;          ///< grey values; 0: estimate_noise_sigma(scan)
  /// z slices denoised at a time (with a halo of search + patch radius): bounds the working
  /// memory at about 40 bytes a voxel of a slab; the result does not depend on it.
  std::int64_t slab_slices = 32;
};

struct NonLocalMeansResult {
  Volume denoised;         ///< same geometry and voxel type as the scan (rounded, clamped)
  double noise_sigma = 0;  ///< σ used (grey values)
  double h = 0;            ///< strength × σ
};

/// The standard deviation of the scan's noise, robust to edges: the median absolute response
/// of a 2D Laplacian-like kernel (Immerkær 1996) over every eighth slice, scaled for
/// Gaussian noise. Throws FileError for a scan not in memory or smaller than 3 × 3 × 1.
[[nodiscard]] double estimate_noise_sigma(const Volume& scan);

/// Each voxel becomes the weighted mean of the voxels in its search window, weighted by how
/// alike their patches are: w = exp(−max(d² − 2σ², 0) / h²), d² the mean squared difference
/// of the two patches (Buades, Coll & Morel 2005, with the noise's own 2σ² removed as Coupé
/// et al. 2008 do); the voxel itself weighs as much as its most alike candidate. Voxels
/// beyond the scan's faces repeat the face. Runs on all cores, slab by slab; the result is
/// the same for any slab size and thread count. Cancelling throws Cancelled.
/// Throws ParameterError for a negative or non-finite option, FileError for a scan not in
/// memory.
[[nodiscard]] NonLocalMeansResult non_local_means(const Volume& scan,
                                                  const NonLocalMeansOptions& options = {},
                                                  Progress progress = {});

}  // namespace burrow::segment
