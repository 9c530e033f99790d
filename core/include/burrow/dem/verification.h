#pragma once
// The LS-DEM verification suite (notes/lsdem.md "Verification cases with known answers"):
// each case builds a small simulation, runs it and compares one measured number with its
// analytic value. `burrow-cli verify` prints them; tests/core/test_dem.cpp asserts them.

#include <string>
#include <vector>

#include "burrow/progress.h"

namespace burrow::dem {

struct VerificationCase {
  std::string name;
  std::string description;  ///< what is measured, in words, with units
  double measured = 0;
  double expected = 0;
  double relative_error = 0;  ///< |measured − expected| / |expected|
  double tolerance = 0;       ///< on the relative error
  bool passed = false;
};

/// Names of every case, in the order run_verification runs them.
[[nodiscard]] std::vector<std::string> verification_case_names();

/// Runs one case by name; throws ParameterError for an unknown name.
[[nodiscard]] VerificationCase run_verification_case(const std::string& name);

/// Runs every case (or those whose name contains `filter`), reporting progress per case.
[[nodiscard]] std::vector<VerificationCase> run_verification(const std::string& filter = {},
                                                             Progress progress = {});

}  // namespace burrow::dem
