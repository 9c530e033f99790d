#include "burrow/dem/contact_damping.h"

#include <cassert>
#include <cmath>
#include <numbers>

namespace burrow::dem {

// δ(0) = 0, δ̇(0) = v0 > 0 (approach), δ̈ = −ω²δ − 2ζωδ̇ while the force ω²δ + 2ζωδ̇ is
// positive. With u the oscillator's phase the force vanishes where
//   sin u (1 − 2ζ²)/s + 2ζ cos u = 0   (s = √(1 − ζ²), under-damped),
// and the outgoing speed there is v0 e^(−ζu/s) (−cos u + (ζ/s) sin u); the over-damped case
// is the same with hyperbolic functions (s = √(ζ² − 1)), the critical one gives e^(−2).
double clamped_restitution(double zeta) {
  assert(zeta >= 0);
  if (zeta == 0)
    return 1;
  if (std::abs(zeta - 1) < 1e-7)
    return std::exp(-2.0);
  if (zeta < 1) {
    const double s = std::sqrt(1 - zeta * zeta);
    const double u = std::numbers::pi - std::atan2(2 * zeta * s, 1 - 2 * zeta * zeta);
    return std::exp(-zeta * u / s) * (-std::cos(u) + zeta / s * std::sin(u));
  }
  const double s = std::sqrt(zeta * zeta - 1);
  const double u = std::atanh(2 * zeta * s / (2 * zeta * zeta - 1));
  // e^(−ζu/s)(−cosh u + (ζ/s) sinh u), written with e^(±u) so that large ζ does not overflow.
  const double grow = std::exp(u * (1 - zeta / s)), decay = std::exp(-u * (1 + zeta / s));
  return 0.5 * ((zeta / s - 1) * grow - (zeta / s + 1) * decay);
}

double damping_ratio_for_restitution(double restitution) {
  assert(restitution > 0 && restitution <= 1);
  if (restitution >= 1)
    return 0;
  // clamped_restitution falls from 1 at ζ = 0 towards 0 as ζ grows (about 1/(2ζ²) for
  // large ζ): bracket, then bisect.
  double low = 0, high = 1;
  while (clamped_restitution(high) > restitution && high < 1e12)
    high *= 2;
  for (int iteration = 0; iteration < 200 && high - low > 1e-14 * high; ++iteration) {
    const double mid = 0.5 * (low + high);
    (clamped_restitution(mid) > restitution ? low : high) = mid;
  }
  return 0.5 * (low + high);
}

double dashpot_stability_limit(double zeta) {
  assert(zeta >= 0);
  // The step's amplification matrix has trace 2 − 2ζh − h² and determinant 1 − 2ζh
  // (h = ω dt); Jury's conditions hold while h² + 4ζh < 4.
  return 2 * (std::sqrt(1 + zeta * zeta) - zeta);
}

double stable_contact_time_step(double m_eff, double k, double restitution, double nodes) {
  return dashpot_stability_limit(damping_ratio_for_restitution(restitution)) *
         std::sqrt(m_eff / (nodes * k));
}

}  // namespace burrow::dem
