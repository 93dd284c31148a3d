#pragma once

#include <array>
#include <string>
#include <vector>

#include "core/tsp/tsp_solver.h"

namespace vantage {

/// One TSPLIB95 instance (.tsp or .atsp). Supported EDGE_WEIGHT_TYPEs: EUC_2D, CEIL_2D, ATT,
/// GEO and EXPLICIT with EDGE_WEIGHT_FORMAT FULL_MATRIX.
struct TsplibInstance {
  std::string name;
  std::string type;                ///< "TSP" or "ATSP".
  std::string edge_weight_type;    ///< e.g. "EUC_2D".
  std::string edge_weight_format;  ///< "FULL_MATRIX" for EXPLICIT instances, else empty.
  int dimension = 0;
  /// NODE_COORD_SECTION, node i at index i (0-based); empty for EXPLICIT instances.
  std::vector<std::array<double, 2>> coords;
  /// EDGE_WEIGHT_SECTION, row-major dimension x dimension; empty for coordinate instances.
  std::vector<double> weights;

  /// TSPLIB integer distance from node i to node j (0-based) by the TSPLIB95 rules.
  /// The diagonal of EXPLICIT matrices ("infinity" markers) is returned as stored.
  double Distance(int i, int j) const;
  /// All distances as a CostMatrix (diagonal set to 0, never read by the solver).
  CostMatrix ToCostMatrix() const;
};

/// Reads a .tsp/.atsp file. Throws InputError(path, ...) when the file is missing, malformed or
/// uses an unsupported type or format.
TsplibInstance ReadTsplib(const std::string& path);

/// Reads a .tour file's TOUR_SECTION as 0-based node indices. Throws InputError when malformed.
std::vector<int> ReadTsplibTour(const std::string& path);

}  // namespace vantage
