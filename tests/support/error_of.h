// Test support: the message of the appfab::Error a call throws ("" when it throws none), so a test
// can check that an error names the file, option or value at fault.
#pragma once

#include <functional>
#include <string>

#include "appfab/core/error.h"

namespace appfab::testing {

inline std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace appfab::testing
