#pragma once
// The narrow phase's pre-filter, shared by the contact kernel (nodes in a slave's bounding
// sphere) and bond creation (nodes within the bond gap of it).

#include <bit>
#include <cstdint>
#include <vector>

#include "engine.h"

#if defined(__SSE2__)
#include <immintrin.h>
#endif

namespace burrow::dem::detail {

/// The master's nodes (indices, ascending, into `near`, which it resizes) whose position
/// M·node + t in the slave's frame lies within √limit2 of the slave's centre, by a cheap
/// single-precision pass: the margin the caller puts on limit2 (1e-4 of r²) is far above
/// float rounding, and the caller redoes the exact test in double, so the outcome is the
/// double one. Four nodes at a time where SSE2 is there (every x86-64); GCC 12 does not
/// vectorise the scalar loop, even split into a mask and a compaction pass.
inline std::uint32_t nodes_in_sphere(const ShapeRef& master, const Mat3& M, const Vec3& t,
                                     float limit2, std::vector<std::uint32_t>& near) {
  const float* xs_lane = master.node_lanes;
  const float* ys_lane = xs_lane + master.lane_count;
  const float* zs_lane = ys_lane + master.lane_count;
  near.resize(master.lane_count);
  std::uint32_t near_count = 0;
  float mf[9], tf[3];
  for (int e = 0; e < 9; ++e)
    mf[e] = static_cast<float>(M[e]);
  for (int e = 0; e < 3; ++e)
    tf[e] = static_cast<float>(t[e]);
  std::uint32_t* out_index = near.data();
#if defined(__SSE2__)
  const std::uint32_t lanes = master.lane_count;
  __m128 mv[9], tv[3];
  for (int e = 0; e < 9; ++e)
    mv[e] = _mm_set1_ps(mf[e]);
  for (int e = 0; e < 3; ++e)
    tv[e] = _mm_set1_ps(tf[e]);
  const __m128 reach = _mm_set1_ps(limit2);
  for (std::uint32_t k = 0; k < lanes; k += 4) {
    const __m128 x = _mm_loadu_ps(xs_lane + k), y = _mm_loadu_ps(ys_lane + k),
                 z = _mm_loadu_ps(zs_lane + k);
    __m128 q[3];
    for (int r = 0; r < 3; ++r)
      q[r] =
          _mm_add_ps(_mm_add_ps(_mm_add_ps(_mm_mul_ps(mv[3 * r], x), _mm_mul_ps(mv[3 * r + 1], y)),
                                _mm_mul_ps(mv[3 * r + 2], z)),
                     tv[r]);
    const __m128 d2 = _mm_add_ps(_mm_add_ps(_mm_mul_ps(q[0], q[0]), _mm_mul_ps(q[1], q[1])),
                                 _mm_mul_ps(q[2], q[2]));
    auto inside = static_cast<unsigned>(_mm_movemask_ps(_mm_cmple_ps(d2, reach)));
    for (; inside != 0; inside &= inside - 1)
      out_index[near_count++] = k + static_cast<std::uint32_t>(std::countr_zero(inside));
  }
  // The padding lanes (zeros) may have passed: they come last.
  while (near_count > 0 && out_index[near_count - 1] >= master.node_count)
    --near_count;
#else
  for (std::uint32_t k = 0; k < master.node_count; ++k) {
    const float x = xs_lane[k], y = ys_lane[k], z = zs_lane[k];
    const float qx = mf[0] * x + mf[1] * y + mf[2] * z + tf[0];
    const float qy = mf[3] * x + mf[4] * y + mf[5] * z + tf[1];
    const float qz = mf[6] * x + mf[7] * y + mf[8] * z + tf[2];
    out_index[near_count] = k;
    near_count += (qx * qx + qy * qy + qz * qz <= limit2) ? 1u : 0u;
  }
#endif
  return near_count;
}

}  // namespace burrow::dem::detail
