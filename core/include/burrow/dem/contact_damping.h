#pragma once
// The normal dashpot of a contact as a property of the pair (docs/algorithms.md "Contact
// damping"): a pair whose N nodes touch is one linear spring of stiffness N·kn with one
// dashpot 2ζ√(N·kn·m_eff), shared evenly among its touching nodes, and the normal force of
// every node is clamped at zero (a dashpot never pulls). These functions give the damping
// ratio ζ of that clamped spring–dashpot and the explicit step it tolerates.

namespace burrow::dem {

/// The coefficient of restitution of a linear spring–dashpot with damping ratio `zeta`
/// (≥ 0) whose force is clamped at zero: the contact ends when k δ + c δ̇ reaches 0, not
/// when δ does, so it rebounds faster than the unclamped oscillator (e^(−πζ/√(1−ζ²))).
/// Exact: the oscillator solved in closed form, under-, critically and over-damped.
[[nodiscard]] double clamped_restitution(double zeta);

/// The damping ratio ζ whose clamped spring–dashpot rebounds with `restitution`, in (0, 1]
/// (1: ζ = 0). Bisection on clamped_restitution, which falls monotonically with ζ; exact to
/// 1e-12 relative. e = 0.4 gives ζ = 0.3545 (the unclamped formula's 0.2800 rebounds with
/// 0.472 once clamped).
[[nodiscard]] double damping_ratio_for_restitution(double restitution);

/// The largest ω·dt at which the engine's leapfrog integrates a spring–dashpot of natural
/// frequency ω and damping ratio ζ stably, the dashpot acting on the half-step velocity
/// before the kick: 2(√(1 + ζ²) − ζ) (2 without damping). The step of a contact of N
/// coplanar nodes between bodies of effective mass m is stable while
/// dt·√(N·kn/m) stays below it.
[[nodiscard]] double dashpot_stability_limit(double zeta);

/// The largest step at which a flat contact of `nodes` touching nodes of stiffness `k`
/// each, between bodies of effective mass `m_eff`, with the clamped dashpot of
/// `restitution`, is stable: dashpot_stability_limit(ζ) √(m_eff / (nodes k)).
[[nodiscard]] double stable_contact_time_step(double m_eff, double k, double restitution,
                                              double nodes);

}  // namespace burrow::dem
