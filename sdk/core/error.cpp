#include "appfab/core/error.h"

#include <cmath>
#include <sstream>

namespace appfab {

std::string_view error_code_name(ErrorCode code) {
  switch (code) {
    case ErrorCode::kInvalidArgument: return "invalid_argument";
    case ErrorCode::kIo: return "io";
    case ErrorCode::kFormat: return "format";
    case ErrorCode::kNotFound: return "not_found";
    case ErrorCode::kDevice: return "device";
    case ErrorCode::kProtocol: return "protocol";
    case ErrorCode::kTimeout: return "timeout";
    case ErrorCode::kNumerical: return "numerical";
    case ErrorCode::kUnsupported: return "unsupported";
    case ErrorCode::kInternal: return "internal";
  }
  return "internal";
}

Error::Error(ErrorCode code, const std::string& message) : std::runtime_error(message), code_(code) {}

void require(bool ok, std::string_view name, double value, std::string_view why) {
  // NaN compares false with everything, so a check written as !(v < lo) or v != 0 would let it
  // through: a NaN value never passes, whatever the comparison said.
  if (ok && !std::isnan(value)) return;
  std::ostringstream os;
  os.precision(10);
  os << name << " = ";
  if (std::isnan(value))
    os << "nan";
  else
    os << value;
  os << ": " << why;
  throw Error(ErrorCode::kInvalidArgument, os.str());
}

void require(bool ok, std::string_view what) {
  if (!ok) throw Error(ErrorCode::kInvalidArgument, std::string(what));
}

}  // namespace appfab
