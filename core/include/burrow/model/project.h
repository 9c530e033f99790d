#pragma once
// The Project: everything Burrow knows about one experiment, as plain values.

#include <optional>
#include <string>
#include <vector>

#include "burrow/model/avatar.h"
#include "burrow/model/contact_list.h"
#include "burrow/model/excavation.h"
#include "burrow/model/grain_table.h"
#include "burrow/model/porosity_field.h"
#include "burrow/model/scan.h"
#include "burrow/model/simulation_frame.h"
#include "burrow/model/tunnel.h"
#include "burrow/params/parameters.h"

namespace burrow {

/// The container the sand sits in: the paper's frustum (flat bottom, conical side).
/// A cylinder has equal radii. Axis along z through `axis_center`.
struct Container {
  Vec3 axis_center{0, 0, 0};  ///< m, centre of the bottom disc
  double bottom_radius{0};    ///< m
  double top_radius{0};       ///< m
  double height{0};           ///< m
  [[nodiscard]] bool defined() const { return height > 0; }
  friend bool operator==(const Container&, const Container&) = default;
};

/// Who made a stage's data, from what.
struct Provenance {
  std::string stage;                ///< "segment", "track", "tunnels", "simulate", ...
  std::string software_version;     ///< Burrow version that ran it
  std::string created_utc;          ///< ISO 8601
  std::string parameters_toml;      ///< the parameters it ran with
  std::vector<std::string> inputs;  ///< "path sha256:…" or "stage:NAME", one per input
  friend bool operator==(const Provenance&, const Provenance&) = default;
};

/// A provenance record for `stage` stamped now (UTC) with this Burrow's version and the
/// parameters as TOML.
[[nodiscard]] Provenance make_provenance(std::string stage, const Parameters& parameters,
                                         std::vector<std::string> inputs);

struct Project {
  std::string name;
  Container container;
  std::vector<Scan> scans;  ///< the reference scan first, then frames in time order
  PorosityField porosity;   ///< of the reference scan's sand (segment)
  GrainTable grains;
  ContactList contacts;  ///< between grains of the reference scan
  AvatarSet avatars;
  Excavation excavation;
  std::vector<Tunnel> tunnels;
  std::vector<SimulationFrame> simulation_frames;
  Parameters parameters;
  std::vector<Provenance> provenance;

  /// The provenance record of `stage`, if that stage has run.
  [[nodiscard]] const Provenance* provenance_of(const std::string& stage) const;
  /// Replaces (or adds) the provenance record of `p.stage`.
  void set_provenance(Provenance p);
  /// The stages whose results are out of date, in the order of `provenance`: a stage is
  /// stale when a stage it lists as an input ("stage:NAME") ran after it (its created_utc
  /// is later) or is stale itself — e.g. tunnels found before the frames were tracked
  /// again. Hand edits restamp the stage they edit (tunnels after a knot edit).
  [[nodiscard]] std::vector<std::string> stale_stages() const;

  friend bool operator==(const Project&, const Project&) = default;
};

}  // namespace burrow
