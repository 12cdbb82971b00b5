// Helpers shared by `appfab capture`, `appfab calibrate` and `appfab measure` (CLI only).
#pragma once

#include <cmath>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

#include "appfab/core/error.h"
#include "numbers.h"

namespace appfab::cli {

// "30", "2.5", "inf" -> mm; Error(kInvalidArgument) naming the option otherwise.
inline double parse_thickness_mm(const std::string& text) {
  if (text == "inf" || text == "infinity") return std::numeric_limits<double>::infinity();
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || !(v > 0) || !std::isfinite(v)) {
    throw Error(ErrorCode::kInvalidArgument,
                "--thickness-mm = '" + text + "': must be a number > 0 or 'inf'");
  }
  return v;
}

// One value for every band, or one per band ("0.5" or "0.5,0.5,0.49,0.5,0.5").
inline std::vector<double> parse_per_band(const std::string& text, int bands, const std::string& option) {
  std::vector<double> v;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = text.find(',', start);
    const std::string item =
        text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    try {
      v.push_back(parse_number(item, option));  // finite, never NaN (numbers.h)
    } catch (const Error&) {
      throw Error(ErrorCode::kInvalidArgument,
                  option + " = '" + text + "': '" + item + "' is not a finite number");
    }
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (v.size() == 1) v.assign(static_cast<std::size_t>(bands), v[0]);
  if (static_cast<int>(v.size()) != bands) {
    throw Error(ErrorCode::kInvalidArgument,
                option + " = '" + text + "': give 1 or " + std::to_string(bands) + " values");
  }
  return v;
}

}  // namespace appfab::cli
