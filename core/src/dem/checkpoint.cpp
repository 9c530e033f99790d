// Checkpoints of a running simulation: the whole changing part of the engine, so that a
// resumed run continues bit for bit. Layout: "BURROWDEM" + version, then the fields in
// the order written below, each vector as its u64 length and its bytes (little-endian
// machines only, checked).

#include <bit>
#include <cstring>
#include <istream>
#include <ostream>
#include <type_traits>

#include "binary_stream.h"
#include "burrow/error.h"
#include "engine.h"

namespace burrow::dem {

using namespace detail;

namespace {

constexpr char magic[] = "BURROWDEM";
// 2: sleeping (per-body sleep state and calm counts, the pairs' kept results).
constexpr std::uint32_t version = 3;

constexpr std::uint64_t max_entries = std::uint64_t{1} << 34;

}  // namespace

void Simulation::save(std::ostream& out) const {
  const Impl& s = *impl_;
  Writer w(out);
  out.write(magic, sizeof magic);
  w.value(version);
  w.value(static_cast<std::uint64_t>(s.model.size()));
  w.vector(s.state.position);
  w.vector(s.state.orientation);
  w.vector(s.state.velocity);
  w.vector(s.state.angular_velocity);
  w.vector(s.state.alive);
  w.vector(s.state.external_force);
  w.vector(s.state.sleep);
  w.vector(s.state.calm_steps);
  w.value(s.mean_contact_force);
  w.value(static_cast<std::uint8_t>(s.fire_active));
  w.value(s.fire_mixing);
  w.value(s.fire_step);
  w.value(s.fire_positive_steps);
  w.value(s.window_contact_force);
  w.vector(s.window_unbalanced);
  w.value(static_cast<std::uint8_t>(s.state.synchronised));
  w.value(s.state.step);
  w.value(s.state.time);
  w.value(static_cast<std::uint64_t>(s.pairs.size()));
  for (const Pair& p : s.pairs) {
    w.value(p.a);
    w.value(p.b);
    w.value(static_cast<std::uint8_t>(p.computed));
    w.vector(p.springs);
  }
  w.vector(s.pair_results);
  w.value(static_cast<std::uint64_t>(s.wall_pairs.size()));
  for (const WallPair& p : s.wall_pairs) {
    w.value(p.body);
    w.value(p.wall);
    w.value(static_cast<std::uint8_t>(p.computed));
    w.vector(p.springs);
  }
  w.vector(s.wall_results);
  w.vector(s.bonds);
  w.vector(s.reference_position);
  w.value(static_cast<std::uint8_t>(s.rebuild_needed));
  w.value(static_cast<std::uint64_t>(s.statistics.broad_phase_rebuilds));
  if (!out)
    throw FileError("simulation checkpoint: could not write (disk full?)");
}

Simulation Simulation::load(DemModel model, std::istream& in) {
  char head[sizeof magic]{};
  in.read(head, sizeof head);
  if (!in || std::memcmp(head, magic, sizeof magic) != 0)
    throw FileError("simulation checkpoint: no BURROWDEM header; expected a Burrow checkpoint");
  Reader r(in);
  const auto v = r.value<std::uint32_t>();
  if (v != version)
    throw FileError("simulation checkpoint: version " + std::to_string(v) + "; expected " +
                    std::to_string(version));
  const auto bodies = r.value<std::uint64_t>();
  if (bodies != model.size())
    throw FileError("simulation checkpoint: " + std::to_string(bodies) +
                    " bodies; the project's model has " + std::to_string(model.size()));
  DemState state;
  state.position = r.vector<Vec3>(bodies);
  state.orientation = r.vector<Quat>(bodies);
  state.velocity = r.vector<Vec3>(bodies);
  state.angular_velocity = r.vector<Vec3>(bodies);
  state.alive = r.vector<std::uint8_t>(bodies);
  state.external_force = r.vector<Vec3>(bodies);
  state.sleep = r.vector<std::uint8_t>(bodies);
  state.calm_steps = r.vector<std::uint32_t>(bodies);
  const auto mean_contact_force = r.value<double>();
  const bool fire_active = r.value<std::uint8_t>() != 0;
  const auto fire_mixing = r.value<double>();
  const auto fire_step = r.value<double>();
  const auto fire_positive_steps = r.value<std::int64_t>();
  const auto window_contact_force = r.value<double>();
  std::vector<Vec3> window_unbalanced = r.vector<Vec3>(bodies);
  state.synchronised = r.value<std::uint8_t>() != 0;
  state.step = r.value<std::int64_t>();
  state.time = r.value<double>();
  if (state.position.size() != bodies || state.orientation.size() != bodies ||
      state.velocity.size() != bodies || state.angular_velocity.size() != bodies ||
      state.alive.size() != bodies || state.external_force.size() != bodies ||
      state.sleep.size() != bodies || state.calm_steps.size() != bodies ||
      window_unbalanced.size() != bodies)
    throw FileError("simulation checkpoint: per-body arrays of the wrong length");
  Simulation sim(std::move(model), std::move(state));
  Impl& s = *sim.impl_;
  s.mean_contact_force = mean_contact_force;
  s.fire_active = fire_active && s.model.fire.enabled;
  s.fire_mixing = fire_mixing;
  s.fire_step = fire_step;
  s.fire_positive_steps = fire_positive_steps;
  s.window_contact_force = window_contact_force;
  s.window_unbalanced = std::move(window_unbalanced);
  const auto pair_count = r.value<std::uint64_t>();
  if (pair_count > max_entries)
    throw FileError("simulation checkpoint: corrupt pair count");
  s.pairs.resize(pair_count);
  for (Pair& p : s.pairs) {
    p.a = r.value<std::uint32_t>();
    p.b = r.value<std::uint32_t>();
    p.computed = r.value<std::uint8_t>() != 0;
    p.springs = r.vector<NodeSpring>(max_entries);
    if (p.a >= bodies || p.b >= bodies)
      throw FileError("simulation checkpoint: corrupt pair");
  }
  s.pair_results = r.vector<PairResult>(pair_count);
  if (s.pair_results.size() != pair_count)
    throw FileError("simulation checkpoint: corrupt pair results");
  const auto wall_count = r.value<std::uint64_t>();
  if (wall_count > max_entries)
    throw FileError("simulation checkpoint: corrupt wall count");
  s.wall_pairs.resize(wall_count);
  for (WallPair& p : s.wall_pairs) {
    p.body = r.value<std::uint32_t>();
    p.wall = r.value<std::uint32_t>();
    p.computed = r.value<std::uint8_t>() != 0;
    p.springs = r.vector<NodeSpring>(max_entries);
    if (p.body >= bodies || p.wall >= s.model.walls.size())
      throw FileError("simulation checkpoint: corrupt wall pair");
  }
  s.wall_results = r.vector<WallResult>(wall_count);
  if (s.wall_results.size() != wall_count)
    throw FileError("simulation checkpoint: corrupt wall results");
  s.bonds = r.vector<Bond>(max_entries);
  for (const Bond& b : s.bonds)
    if (b.a >= bodies || b.b >= bodies)
      throw FileError("simulation checkpoint: corrupt bond");
  s.reference_position = r.vector<Vec3>(bodies);
  s.rebuild_needed = r.value<std::uint8_t>() != 0;
  s.statistics.broad_phase_rebuilds = r.value<std::uint64_t>();
  s.rebuild_pair_lists();
  s.rebuild_bond_lists();
  return sim;
}

}  // namespace burrow::dem
