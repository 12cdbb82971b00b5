// Test support: the message (error_of) or the code (code_of) of the appfab::Error a call throws, so a
// test can check that an error names the file, option or value at fault and is of the right kind.
// error_of returns "" when the call throws nothing; code_of then records a test failure and returns
// ErrorCode::kInternal. has(s, part): whether the text s contains part.
#pragma once

#include <gtest/gtest.h>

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

inline ErrorCode code_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.code();
  }
  ADD_FAILURE() << "no appfab::Error thrown";
  return ErrorCode::kInternal;
}

inline bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace appfab::testing
