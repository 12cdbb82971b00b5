#include "appfab/core/bands.h"

#include <cmath>
#include <sstream>

#include "appfab/core/error.h"

namespace appfab {

void check_band_centres(const std::vector<double>& a_nm, const std::string& a_what,
                        const std::vector<double>& b_nm, const std::string& b_what, double tolerance_nm) {
  if (a_nm.size() != b_nm.size()) {
    std::ostringstream os;
    os << a_what << " has " << a_nm.size() << " band(s), " << b_what << " " << b_nm.size();
    throw Error(ErrorCode::kInvalidArgument, os.str());
  }
  for (std::size_t i = 0; i < a_nm.size(); ++i) {
    if (std::abs(a_nm[i] - b_nm[i]) <= tolerance_nm) continue;  // false for NaN: never a match
    std::ostringstream os;
    os << "band " << i << ": " << a_nm[i] << " nm in " << a_what << " but " << b_nm[i] << " nm in " << b_what
       << " (the centres must agree within " << tolerance_nm << " nm)";
    throw Error(ErrorCode::kInvalidArgument, os.str());
  }
}

}  // namespace appfab
