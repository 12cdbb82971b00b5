#include "appfab/io/json_fields.h"

#include <cmath>
#include <sstream>

#include "appfab/core/error.h"

namespace appfab {
namespace {

// A value as the user wrote it, shortened for a message.
std::string brief(const nlohmann::json& v) {
  std::string s = v.dump();
  if (s.size() > 40) s = s.substr(0, 37) + "...";
  return s;
}

// "got array", "got number 2.5", "got null (NaN or infinity)".
std::string got(const nlohmann::json& v) {
  if (v.is_null()) return "got null";
  if (v.is_object() || v.is_array()) return std::string("got ") + v.type_name();
  return std::string("got ") + v.type_name() + " " + brief(v);
}

std::string child(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

// Built with a stream: GCC 12 at -O3 warns falsely (-Wrestrict) on "[" + std::to_string(i).
std::string element(const std::string& path, std::size_t i) {
  std::ostringstream os;
  os << path << '[' << i << ']';
  return os.str();
}

}  // namespace

void json_field_error(const std::string& file, const std::string& field, const std::string& why) {
  std::string m;
  if (!file.empty()) m = "'" + file + "': ";
  if (!field.empty()) m += field + ": ";
  throw Error(ErrorCode::kFormat, m + why);
}

int check_header(const nlohmann::json& doc, const std::string& file, std::string_view format,
                 int newest_version) {
  return check_header(JsonField(doc, file), format, newest_version);
}

int check_header(const JsonField& doc, std::string_view format, int newest_version) {
  doc.object();
  const JsonField fmt = doc["format"];
  const std::string f = fmt.text();
  if (f != format) fmt.fail("'" + f + "' is not '" + std::string(format) + "'");
  const JsonField v = doc["version"];
  const auto newer = [&](const std::string& version) {
    v.fail(version + " is newer than this build reads (" + std::to_string(newest_version) +
           "); update appfab");
  };
  if (!v.json().is_number_integer()) v.fail("must be an integer, " + got(v.json()));
  if (v.json().is_number_unsigned() &&
      v.json().get<std::uint64_t>() > static_cast<std::uint64_t>(newest_version))
    newer(brief(v.json()));
  const auto version = v.json().get<std::int64_t>();
  if (version < 1) v.fail(std::to_string(version) + " is not a valid version");
  if (version > newest_version) newer(std::to_string(version));
  return static_cast<int>(version);
}

void JsonField::fail(const std::string& why) const {
  json_field_error(*file_, path_.empty() ? "document" : path_, why);
}

const JsonField& JsonField::object() const {
  if (!v_->is_object()) fail("must be an object, " + got(*v_));
  return *this;
}

const JsonField& JsonField::array() const {
  if (!v_->is_array()) fail("must be an array, " + got(*v_));
  return *this;
}

std::size_t JsonField::size() const { return array().v_->size(); }

bool JsonField::has(const std::string& key) const { return object().v_->contains(key); }

std::optional<JsonField> JsonField::find(const std::string& key) const {
  const auto it = object().v_->find(key);
  if (it == v_->end()) return std::nullopt;
  return JsonField(*it, *file_, child(path_, key));
}

JsonField JsonField::operator[](const std::string& key) const {
  const auto it = object().v_->find(key);
  if (it == v_->end()) json_field_error(*file_, child(path_, key), "missing field");
  return JsonField(*it, *file_, child(path_, key));
}

JsonField JsonField::operator[](std::size_t i) const {
  if (i >= size())
    fail("has " + std::to_string(v_->size()) + " elements, needs at least " + std::to_string(i + 1));
  return JsonField((*v_)[i], *file_, element(path_, i));
}

double JsonField::number() const {
  if (v_->is_null()) fail("must be a finite number, got null (NaN or infinity)");
  if (!v_->is_number()) fail("must be a number, " + got(*v_));
  const double x = v_->get<double>();
  if (!std::isfinite(x)) fail("must be a finite number, got " + brief(*v_));
  return x;
}

std::int64_t JsonField::integer(std::int64_t lo, std::int64_t hi) const {
  if (!v_->is_number_integer()) fail("must be an integer, " + got(*v_));
  const auto range = "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  if (v_->is_number_unsigned() &&
      v_->get<std::uint64_t>() > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
    fail(brief(*v_) + ": " + range);
  const auto i = v_->get<std::int64_t>();
  if (i < lo || i > hi) fail(std::to_string(i) + ": " + range);
  return i;
}

std::string JsonField::text() const {
  if (!v_->is_string()) fail("must be a string, " + got(*v_));
  return v_->get<std::string>();
}

bool JsonField::boolean() const {
  if (!v_->is_boolean()) fail("must be true or false, " + got(*v_));
  return v_->get<bool>();
}

std::vector<double> JsonField::numbers() const {
  if (!v_->is_array()) fail("must be an array of numbers, " + got(*v_));
  std::vector<double> out;
  out.reserve(v_->size());
  for (std::size_t i = 0; i < v_->size(); ++i) {
    const auto& e = (*v_)[i];
    // The common case without building a path per element (profiles hold 10^6 samples).
    if (e.is_number() && std::isfinite(e.get<double>()))
      out.push_back(e.get<double>());
    else
      out.push_back(JsonField(e, *file_, element(path_, i)).number());
  }
  return out;
}

std::vector<double> JsonField::numbers(std::size_t count) const {
  if (!v_->is_array() || v_->size() != count)
    fail("must be an array of " + std::to_string(count) + " numbers, " +
         (v_->is_array() ? "got " + std::to_string(v_->size()) : got(*v_)));
  return numbers();
}

std::vector<std::string> JsonField::texts() const {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < size(); ++i) out.push_back((*this)[i].text());
  return out;
}

double JsonField::number_or(const std::string& key, double fallback) const {
  const auto f = find(key);
  return f ? f->number() : fallback;
}

std::string JsonField::text_or(const std::string& key, const std::string& fallback) const {
  const auto f = find(key);
  return f ? f->text() : fallback;
}

bool JsonField::boolean_or(const std::string& key, bool fallback) const {
  const auto f = find(key);
  return f ? f->boolean() : fallback;
}

}  // namespace appfab
