// Numbers in the recipe module's error messages and reports (internal).
#pragma once

#include <sstream>
#include <string>

namespace appfab::recipe::detail {

// Shortest round-trip-ish text of v (ostream default precision), as messages print values.
inline std::string num(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

}  // namespace appfab::recipe::detail
