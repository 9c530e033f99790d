#!/usr/bin/python3
"""Segments a scan with scikit-image and SciPy, independently of Burrow, for the
cross-check of docs/performance.md ("Segmentation cross-check").

The usual recipe (notes/science.md §1): mask the container, binarise at the midpoint of
the histogram's pore and solid peaks, Euclidean distance map of the solid, h-maxima
markers (h = 1.5 voxels), marker-controlled watershed of the inverted distance, fully
connected, no lines, masked by the solid, objects under 200 voxels removed.

usage: skimage_segment.py SCAN.tif TRUTH.h5 OUT_LABELS.tif [--residue]
"""
import sys
import time

import h5py
import numpy as np
import tifffile
from scipy import ndimage
from skimage import morphology, segmentation

scan_path, truth_path, out_path = sys.argv[1:4]
started = time.time()
scan = tifffile.imread(scan_path).astype(np.float32)  # (z, y, x)
with h5py.File(truth_path) as f:
    c = f["container"].attrs
    centre, r0, r1, height = (c["axis_center_m"], c["bottom_radius_m"], c["top_radius_m"],
                              c["height_m"])
    voxel = f.attrs["hr_voxel_m"]
# Container mask, one voxel inside the wall (voxel 0's centre at the frame origin).
z, y, x = [np.arange(n) * voxel for n in scan.shape]
zz = z[:, None, None] - centre[2]
radius = r0 + (r1 - r0) * zz / height - voxel
inside = ((x[None, None, :] - centre[0]) ** 2 + (y[None, :, None] - centre[1]) ** 2
          < radius ** 2) & (zz >= voxel) & (zz <= height - voxel)

# Pore and solid peaks: the two highest maxima of the smoothed histogram of the inside.
values = scan[inside]
hist, edges = np.histogram(values, bins=256)
hist = ndimage.gaussian_filter1d(hist.astype(float), 2)
centres = 0.5 * (edges[1:] + edges[:-1])
peaks = [i for i in range(1, 255) if hist[i] >= hist[i - 1] and hist[i] >= hist[i + 1]]
peaks = sorted(peaks, key=lambda i: -hist[i])
first = peaks[0]
second = next(i for i in peaks[1:] if abs(i - first) > 256 / 5)
pore, solid = sorted([centres[first], centres[second]])
threshold = 0.5 * (pore + solid)

mask = (scan > threshold) & inside
distance = ndimage.distance_transform_edt(mask).astype(np.float32)
if "--residue" in sys.argv:
    # skimage's own h_maxima: points at least h above the reconstruction. Two equal peaks
    # of one dome (an elongated grain) become two markers.
    markers_mask = morphology.h_maxima(distance, 1.5, footprint=np.ones((3, 3, 3))) & mask
else:
    # The h-maxima transform (Soille): regional maxima of the reconstruction by dilation of
    # distance − h under the distance; a dome's plateau is one marker.
    reconstructed = morphology.reconstruction(distance - 1.5, distance, method="dilation")
    markers_mask = morphology.local_maxima(reconstructed, connectivity=3) & mask
markers, count = ndimage.label(markers_mask, structure=np.ones((3, 3, 3)))
labels = segmentation.watershed(-distance, markers, mask=mask, connectivity=3,
                                watershed_line=False)
labels = morphology.remove_small_objects(labels, min_size=200)
labels, _, _ = segmentation.relabel_sequential(labels)
tifffile.imwrite(out_path, labels.astype(np.uint32))
print(f"skimage: {labels.max()} grains from {count} markers in {time.time() - started:.1f} s")
