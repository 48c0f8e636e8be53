#pragma once
// Reading the models' JSON files strictly: every missing field, wrong type,
// version or non-finite number is an Error naming the file and the field.

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "midsize/sim/result.hpp"

namespace midsize::models::detail {

/// Parses JSON; a syntax error names the line and column.
inline Result<nlohmann::json> parse_json(std::string_view text, const std::string& file) {
  try {
    return nlohmann::json::parse(text.begin(), text.end());
  } catch (const nlohmann::json::parse_error& e) {
    int line = 1, column = 1;
    const std::size_t upto = std::min(e.byte == 0 ? 0 : e.byte - 1, text.size());
    for (std::size_t i = 0; i < upto; ++i) {
      if (text[i] == '\n') {
        ++line;
        column = 1;
      } else {
        ++column;
      }
    }
    const bool truncated = e.byte >= text.size();
    return Error{truncated ? "the file ends early (truncated JSON)" : "not valid JSON", file, line,
                 column};
  } catch (const nlohmann::json::exception& e) {
    // what else the parser refuses: a number too large for a double (1e999)
    return Error{std::string("not valid JSON: ") +
                     (e.id == 406 ? "a number out of the range of a double" : e.what()),
                 file};
  }
}

/// Field access that remembers the first failure.
class JsonReader {
 public:
  explicit JsonReader(std::string file) : file_(std::move(file)) {}
  const Error& error() const { return error_; }
  bool fail(std::string why) {
    error_ = Error{std::move(why), file_};
    return false;
  }

  bool expect_format(const nlohmann::json& doc, const std::string& format, int version) {
    if (!doc.is_object()) return fail("expected a JSON object");
    auto f = doc.find("format");
    if (f == doc.end() || !f->is_string() || f->get<std::string>() != format)
      return fail("not a " + format + " file (its \"format\" is not \"" + format + "\")");
    auto v = doc.find("version");
    if (v == doc.end() || !v->is_number_integer())
      return fail("\"version\": missing or not an integer");
    if (v->get<int>() != version)
      return fail("version " + std::to_string(v->get<int>()) + " of " + format +
                  "; this build reads version " + std::to_string(version));
    return true;
  }
  const nlohmann::json* field(const nlohmann::json& obj, const std::string& key,
                              nlohmann::json::value_t type, const std::string& where = {}) {
    const std::string place = where.empty() ? key : where + "." + key;
    if (!obj.is_object()) {
      fail(where + ": expected an object");
      return nullptr;
    }
    auto it = obj.find(key);
    if (it == obj.end()) {
      fail("\"" + place + "\" is missing");
      return nullptr;
    }
    const bool number = type == nlohmann::json::value_t::number_float;
    if (number ? !it->is_number() : it->type() != type) {
      fail("\"" + place + "\" has the wrong type (" + std::string(it->type_name()) + ")");
      return nullptr;
    }
    return &*it;
  }
  bool string_field(const nlohmann::json& obj, const std::string& key, std::string& out) {
    const nlohmann::json* f = field(obj, key, nlohmann::json::value_t::string);
    if (!f) return false;
    out = f->get<std::string>();
    return true;
  }
  bool string_list(const nlohmann::json& obj, const std::string& key, std::vector<std::string>& out,
                   const std::string& where = {}) {
    const nlohmann::json* f = field(obj, key, nlohmann::json::value_t::array, where);
    if (!f) return false;
    out.clear();
    for (const auto& s : *f) {
      if (!s.is_string()) return fail("\"" + key + "\": expected a list of strings");
      out.push_back(s.get<std::string>());
    }
    return true;
  }
  bool number(const nlohmann::json& obj, const std::string& key, double& out,
              const std::string& where) {
    const nlohmann::json* f = field(obj, key, nlohmann::json::value_t::number_float, where);
    if (!f) return false;
    out = f->get<double>();
    if (!std::isfinite(out)) return fail("\"" + where + "." + key + "\" is not finite");
    return true;
  }
  bool integer(const nlohmann::json& obj, const std::string& key, long long& out,
               const std::string& where) {
    if (!obj.is_object()) return fail(where + ": expected an object");
    auto it = obj.find(key);
    if (it == obj.end()) return fail("\"" + where + "." + key + "\" is missing");
    if (!it->is_number_integer())
      return fail("\"" + where + "." + key + "\" is not an integer");
    out = it->get<long long>();
    return true;
  }
  bool numbers(const nlohmann::json& obj, const std::string& key, std::vector<double>& out,
               const std::string& where) {
    const nlohmann::json* f = field(obj, key, nlohmann::json::value_t::array, where);
    if (!f) return false;
    out.clear();
    for (const auto& v : *f) {
      if (!v.is_number()) return fail("\"" + where + "." + key + "\": expected numbers");
      out.push_back(v.get<double>());
      if (!std::isfinite(out.back())) return fail("\"" + where + "." + key + "\": not finite");
    }
    return true;
  }

 private:
  std::string file_;
  Error error_;
};

}  // namespace midsize::models::detail
