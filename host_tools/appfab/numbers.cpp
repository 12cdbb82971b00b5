// Numbers on the command line (contract in numbers.h).
#include "numbers.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>

#include "appfab/core/error.h"

namespace appfab::cli {
namespace {

std::string trimmed(const std::string& s) {
  const auto a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  const auto b = s.find_last_not_of(" \t");
  return s.substr(a, b - a + 1);
}

// The text of a decimal integer without leading zeros, or "" with `why` set.
std::string canonical_integer(const std::string& text, bool is_unsigned, std::string& why) {
  std::size_t k = 0;
  std::string sign;
  if (k < text.size() && (text[k] == '+' || text[k] == '-')) {
    if (text[k] == '-') sign = "-";
    ++k;
  }
  const std::string digits = text.substr(k);
  const bool all_digits = !digits.empty() && digits.find_first_not_of("0123456789") == std::string::npos;
  if (!all_digits) {
    why = "'" + text + "' is not a whole number";
    return "";
  }
  if (is_unsigned && sign == "-") {
    why = "'" + text + "' is negative; a whole number >= 0 is needed";
    return "";
  }
  const auto nz = digits.find_first_not_of('0');
  const std::string body = nz == std::string::npos ? "0" : digits.substr(nz);
  return (body == "0" ? "" : sign) + body;
}

void guard(CLI::App* app) {
  for (CLI::Option* opt : app->get_options()) {
    if (opt->get_type_size_max() < 1) continue;  // flags
    const std::string type = opt->get_type_name();
    const std::string base = type.substr(0, type.find(':'));
    if (base == "INT" || base == "UINT") {
      const bool is_unsigned = base == "UINT";
      opt->transform(CLI::Validator(
          [is_unsigned](std::string& value) {
            std::string why;
            const std::string c = canonical_integer(value, is_unsigned, why);
            if (c.empty()) return why;
            value = c;
            return std::string();
          },
          "", "whole number"));
    } else if (base == "FLOAT") {
      opt->transform(CLI::Validator(
          [](std::string& value) {
            char* end = nullptr;
            const long double v = std::strtold(value.c_str(), &end);
            if (end != value.c_str() && *end == '\0' && std::isnan(v))
              return std::string("'" + value + "' is not a number (NaN is never a valid value)");
            return std::string();
          },
          "", "not NaN"));
    }
  }
  for (CLI::App* sub : app->get_subcommands({})) guard(sub);
}

}  // namespace

void guard_number_options(CLI::App& app) { guard(&app); }

double parse_number(const std::string& text, const std::string& option, bool allow_inf) {
  const std::string t = trimmed(text);
  const std::string expected = allow_inf ? "a number or 'inf'" : "a finite number";
  if (t.empty()) throw Error(ErrorCode::kInvalidArgument, option + " = '" + text + "': expected " + expected);
  if (allow_inf && (t == "inf" || t == "infinity" || t == "Inf" || t == "+inf"))
    return std::numeric_limits<double>::infinity();
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  if (end == t.c_str() || *end != '\0')
    throw Error(ErrorCode::kInvalidArgument, option + " = '" + text + "': expected " + expected);
  if (std::isnan(v))
    throw Error(ErrorCode::kInvalidArgument,
                option + " = '" + text + "': not a number (NaN is never a valid value)");
  if (std::isinf(v)) {
    if (errno == ERANGE)
      throw Error(ErrorCode::kInvalidArgument,
                  option + " = '" + text + "': out of the range of a double (about 1.8e308)");
    if (!allow_inf)
      throw Error(ErrorCode::kInvalidArgument, option + " = '" + text + "': expected " + expected);
  }
  if (errno == ERANGE && v == 0)
    throw Error(ErrorCode::kInvalidArgument,
                option + " = '" + text + "': too small to be told from 0 in a double");
  return v;
}

std::vector<double> parse_numbers(const std::string& text, const std::string& option, std::size_t count) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  std::size_t items = 0;
  while (std::getline(ss, item, ',')) {
    ++items;
    out.push_back(parse_number(item, option));
  }
  if (!text.empty() && text.back() == ',') ++items;  // a trailing empty item
  if (count > 0 && (items != count || out.size() != count))
    throw Error(ErrorCode::kInvalidArgument, option + " = '" + text + "': expected " + std::to_string(count) +
                                                 " comma-separated numbers, got " + std::to_string(items));
  if (out.empty())
    throw Error(ErrorCode::kInvalidArgument, option + " = '" + text + "': give at least one number");
  if (items != out.size())
    throw Error(ErrorCode::kInvalidArgument, option + " = '" + text + "': an empty item");
  return out;
}

void usage_error(const std::string& message) {
  throw CLI::RequiredError(message, CLI::ExitCodes::RequiredError);
}

}  // namespace appfab::cli
