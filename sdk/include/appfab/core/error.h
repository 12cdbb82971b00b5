// appfab::Error — the one exception type thrown by host code.
//
// Contract
//   Every failure in the SDK, geometry and host tools is reported by throwing appfab::Error.
//   An Error carries a code from the small ErrorCode enum and a message that names the file,
//   parameter or value at fault ("thickness_mm = -2: must be > 0"). The `appfab` command line
//   catches it once, prints what() on stderr and exits with status 1.
//   Firmware never throws: it returns firmware error codes, which the SDK turns into Errors with
//   code kDevice and the device's {code, detail} in the message.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

namespace appfab {

enum class ErrorCode {
  kInvalidArgument,  // a parameter or option value is out of its documented range
  kIo,               // a file or device could not be opened, read or written
  kFormat,           // a file's content is malformed (bad JSON, truncated EXR, NaN, wrong version)
  kNotFound,         // a named thing (file, device, band, pigment) does not exist
  kDevice,           // the instrument reported an error, or went away
  kProtocol,         // a frame failed CRC/decoding, or a version mismatch
  kTimeout,          // a call did not complete within its deadline
  kNumerical,        // a computation did not converge or produced non-finite values
  kUnsupported,      // valid request that this build or machine cannot serve
  kInternal,         // a broken invariant: a bug in appfab
};

// Short stable name of a code ("invalid_argument"), used in JSON output.
std::string_view error_code_name(ErrorCode code);

class Error : public std::runtime_error {
 public:
  Error(ErrorCode code, const std::string& message);
  ErrorCode code() const noexcept { return code_; }

 private:
  ErrorCode code_;
};

// Throws Error(kInvalidArgument, "<name> = <value>: <why>") unless `ok`; a NaN `value` always
// throws ("<name> = nan: <why>"), whatever `ok` says, so no comparison lets NaN through.
// Used by the validate() methods of options structs.
void require(bool ok, std::string_view name, double value, std::string_view why);
void require(bool ok, std::string_view what);

}  // namespace appfab
