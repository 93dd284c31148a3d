#include "formats/tsplib.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "core/common/errors.h"

namespace vantage {
namespace {

std::string Trim(const std::string& s) {
  const size_t first = s.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return "";
  const size_t last = s.find_last_not_of(" \t\r\n");
  return s.substr(first, last - first + 1);
}

std::vector<std::string> ReadLines(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    throw InputError(path, "cannot open the file; check that the path exists and is readable");
  }
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(in, line)) lines.push_back(line);
  return lines;
}

// Splits "KEY : value" / "KEY: value" / "KEY" into a trimmed key and value.
void SplitHeader(const std::string& line, std::string* key, std::string* value) {
  const size_t colon = line.find(':');
  if (colon == std::string::npos) {
    *key = Trim(line);
    value->clear();
  } else {
    *key = Trim(line.substr(0, colon));
    *value = Trim(line.substr(colon + 1));
  }
}

// Reads `count` numbers from lines[*index ...], advancing *index past the lines consumed.
std::vector<double> ReadNumbers(const std::string& path, const std::vector<std::string>& lines,
                                size_t* index, size_t count, const std::string& section) {
  std::vector<double> numbers;
  // The count comes from the header: reserve a bounded amount, the rest grows as the file
  // delivers it (a header claiming 10^12 numbers must not allocate them).
  numbers.reserve(std::min<size_t>(count, size_t{1} << 16));
  while (numbers.size() < count && *index < lines.size()) {
    std::istringstream tokens(lines[*index]);
    std::string token;
    while (numbers.size() < count && tokens >> token) {
      char* endp = nullptr;
      const double v = std::strtod(token.c_str(), &endp);
      // TSPLIB distances are integers: a coordinate or weight beyond 10^9 (or not finite) is
      // no instance (and would overflow the integer rounding of the distances).
      if (endp == token.c_str() || *endp != '\0' || !std::isfinite(v) || std::abs(v) > 1e9) {
        throw InputError(path, section + ": '" + token + "' on line " + std::to_string(*index + 1) +
                                   " is not a number of at most 10^9 in magnitude, or the "
                                   "section holds fewer entries than DIMENSION requires");
      }
      numbers.push_back(v);
    }
    ++*index;
  }
  if (numbers.size() < count) {
    throw InputError(path, section + " ends after " + std::to_string(numbers.size()) +
                               " numbers but " + std::to_string(count) +
                               " are required by DIMENSION");
  }
  return numbers;
}

int ParseDimension(const std::string& path, const std::string& value) {
  char* endp = nullptr;
  const long d = std::strtol(value.c_str(), &endp, 10);
  if (endp == value.c_str() || Trim(endp) != "" || d < 1 || d > 1000000) {
    throw InputError(path, "DIMENSION '" + value + "' is not a positive integer");
  }
  return static_cast<int>(d);
}

int Nint(double x) { return static_cast<int>(x + 0.5); }

// TSPLIB95 GEO: coordinates are DDD.MM (degrees and minutes).
double GeoRadians(double x) {
  constexpr double kPi = 3.141592;
  const int deg = static_cast<int>(x);
  const double min = x - deg;
  return kPi * (deg + 5.0 * min / 3.0) / 180.0;
}

}  // namespace

double TsplibInstance::Distance(int i, int j) const {
  if (edge_weight_type == "EXPLICIT") {
    return weights[static_cast<size_t>(i) * dimension + j];
  }
  const double dx = coords[i][0] - coords[j][0];
  const double dy = coords[i][1] - coords[j][1];
  if (edge_weight_type == "EUC_2D") return Nint(std::sqrt(dx * dx + dy * dy));
  if (edge_weight_type == "CEIL_2D") return std::ceil(std::sqrt(dx * dx + dy * dy));
  if (edge_weight_type == "ATT") {
    const double r = std::sqrt((dx * dx + dy * dy) / 10.0);
    const int t = Nint(r);
    return t < r ? t + 1 : t;
  }
  // GEO
  if (i == j) return 0.0;
  constexpr double kEarthRadiusKm = 6378.388;
  const double lat_i = GeoRadians(coords[i][0]);
  const double lon_i = GeoRadians(coords[i][1]);
  const double lat_j = GeoRadians(coords[j][0]);
  const double lon_j = GeoRadians(coords[j][1]);
  const double q1 = std::cos(lon_i - lon_j);
  const double q2 = std::cos(lat_i - lat_j);
  const double q3 = std::cos(lat_i + lat_j);
  return static_cast<int>(kEarthRadiusKm * std::acos(0.5 * ((1.0 + q1) * q2 - (1.0 - q1) * q3)) +
                          1.0);
}

CostMatrix TsplibInstance::ToCostMatrix() const {
  CostMatrix m(dimension);
  for (int i = 0; i < dimension; ++i) {
    for (int j = 0; j < dimension; ++j) {
      if (i != j) m.at(i, j) = Distance(i, j);
    }
  }
  return m;
}

TsplibInstance ReadTsplib(const std::string& path) {
  const std::vector<std::string> lines = ReadLines(path);
  TsplibInstance inst;
  bool have_coords = false;
  bool have_weights = false;
  size_t index = 0;
  while (index < lines.size()) {
    std::string key;
    std::string value;
    SplitHeader(lines[index], &key, &value);
    ++index;
    if (key.empty()) continue;
    if (key == "EOF") break;
    if (key == "NAME") {
      inst.name = value;
    } else if (key == "TYPE") {
      inst.type = value;
    } else if (key == "DIMENSION") {
      // Once, and before the data: the sections were sized by it.
      if (inst.dimension > 0) {
        throw InputError(path, "DIMENSION appears twice; keep one, in the header");
      }
      inst.dimension = ParseDimension(path, value);
    } else if (key == "EDGE_WEIGHT_TYPE") {
      inst.edge_weight_type = value;
    } else if (key == "EDGE_WEIGHT_FORMAT") {
      inst.edge_weight_format = value;
    } else if (key == "NODE_COORD_SECTION" || key == "EDGE_WEIGHT_SECTION") {
      if (inst.dimension < 1) {
        throw InputError(path, key + " appears before DIMENSION; put DIMENSION in the header");
      }
      const size_t n = static_cast<size_t>(inst.dimension);
      if ((key == "NODE_COORD_SECTION" && have_coords) ||
          (key == "EDGE_WEIGHT_SECTION" && have_weights)) {
        throw InputError(path, key + " appears twice; keep one");
      }
      if (key == "NODE_COORD_SECTION") {
        const std::vector<double> v = ReadNumbers(path, lines, &index, 3 * n, key);
        inst.coords.assign(n, {0.0, 0.0});
        std::vector<char> seen(n, 0);
        for (size_t k = 0; k < n; ++k) {
          const long id = std::lround(v[3 * k]);
          if (id < 1 || id > static_cast<long>(n) || seen[id - 1]) {
            throw InputError(path, "NODE_COORD_SECTION: node id " + std::to_string(id) +
                                       " is out of 1.." + std::to_string(n) + " or repeated");
          }
          seen[id - 1] = 1;
          inst.coords[id - 1] = {v[3 * k + 1], v[3 * k + 2]};
        }
        have_coords = true;
      } else {
        if (inst.edge_weight_format != "FULL_MATRIX") {
          throw InputError(path, "EDGE_WEIGHT_FORMAT '" + inst.edge_weight_format +
                                     "' is not supported; only FULL_MATRIX is");
        }
        inst.weights = ReadNumbers(path, lines, &index, n * n, key);
        have_weights = true;
      }
    }
    // Other keys (COMMENT, DISPLAY_DATA_TYPE, ...) carry nothing we need.
  }
  if (inst.dimension < 1) throw InputError(path, "DIMENSION is missing from the header");
  const std::string& t = inst.edge_weight_type;
  if (t == "EXPLICIT") {
    if (!have_weights) throw InputError(path, "EXPLICIT instance without EDGE_WEIGHT_SECTION");
  } else if (t == "EUC_2D" || t == "CEIL_2D" || t == "ATT" || t == "GEO") {
    if (!have_coords) throw InputError(path, t + " instance without NODE_COORD_SECTION");
  } else {
    throw InputError(path, "EDGE_WEIGHT_TYPE '" + t +
                               "' is not supported; use EUC_2D, CEIL_2D, ATT, GEO or EXPLICIT");
  }
  return inst;
}

std::vector<int> ReadTsplibTour(const std::string& path) {
  const std::vector<std::string> lines = ReadLines(path);
  int dimension = -1;
  size_t index = 0;
  while (index < lines.size()) {
    std::string key;
    std::string value;
    SplitHeader(lines[index], &key, &value);
    ++index;
    if (key == "DIMENSION") dimension = ParseDimension(path, value);
    if (key != "TOUR_SECTION") continue;
    std::vector<int> tour;
    for (; index < lines.size(); ++index) {
      std::istringstream tokens(lines[index]);
      std::string token;
      while (tokens >> token) {
        if (token == "-1" || token == "EOF") {
          if (dimension > 0 && static_cast<int>(tour.size()) != dimension) {
            throw InputError(path, "TOUR_SECTION has " + std::to_string(tour.size()) +
                                       " nodes but DIMENSION is " + std::to_string(dimension));
          }
          return tour;
        }
        char* endp = nullptr;
        const long id = std::strtol(token.c_str(), &endp, 10);
        if (endp == token.c_str() || *endp != '\0' || id < 1) {
          throw InputError(path, "TOUR_SECTION: '" + token + "' is not a node id >= 1");
        }
        tour.push_back(static_cast<int>(id - 1));
      }
    }
    throw InputError(path, "TOUR_SECTION is not terminated by -1");
  }
  throw InputError(path, "no TOUR_SECTION found");
}

}  // namespace vantage
