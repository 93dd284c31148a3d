#include "formats/internal/json_util.h"

#include <sstream>

#include "core/common/errors.h"

namespace vantage::internal {
namespace {

bool IsFlat(const Json& j) {
  if (!j.is_structured()) return true;
  for (const auto& c : j) {
    if (c.is_object()) return false;
    if (c.is_array()) {
      for (const auto& cc : c)
        if (cc.is_structured()) return false;
    }
  }
  return j.size() <= 24;
}

void Dump(const Json& j, int depth, std::ostringstream& out) {
  if (IsFlat(j)) {
    out << j.dump();
    return;
  }
  const std::string pad(2 * (depth + 1), ' ');
  const std::string close_pad(2 * depth, ' ');
  if (j.is_object()) {
    out << "{\n";
    size_t i = 0;
    for (auto it = j.begin(); it != j.end(); ++it, ++i) {
      out << pad << Json(it.key()).dump() << ": ";
      Dump(it.value(), depth + 1, out);
      out << (i + 1 < j.size() ? ",\n" : "\n");
    }
    out << close_pad << "}";
  } else {
    // An array of records: one record per line.
    out << "[\n";
    for (size_t i = 0; i < j.size(); ++i) {
      out << pad;
      if (j[i].is_object()) {
        out << j[i].dump();
      } else {
        Dump(j[i], depth + 1, out);
      }
      out << (i + 1 < j.size() ? ",\n" : "\n");
    }
    out << close_pad << "]";
  }
}

}  // namespace

std::string PrettyDump(const Json& j) {
  std::ostringstream out;
  Dump(j, 0, out);
  out << "\n";
  return out.str();
}

Eigen::Vector3d ReadVec3(const Json& j, const std::string& key, const std::string& file) {
  if (!j.is_array() || j.size() != 3) {
    throw InputError(file, "\"" + key + "\" must be an array of three numbers [x, y, z]");
  }
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    if (!j[static_cast<size_t>(i)].is_number()) {
      throw InputError(file, "\"" + key + "\" must hold numbers only");
    }
    v[i] = j[static_cast<size_t>(i)].get<double>();
  }
  if (!v.allFinite()) throw InputError(file, "\"" + key + "\" must be finite");
  return v;
}

}  // namespace vantage::internal
