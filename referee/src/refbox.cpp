#include "midsize/referee/refbox.hpp"

#include <nlohmann/json.hpp>

namespace midsize::referee::refbox {
namespace {

using json = nlohmann::json;

std::string with_nul(const json& j) {
  std::string s = j.dump();
  s.push_back('\0');
  return s;
}

/// An array of exactly n numbers (null allowed where `nulls`).
std::optional<std::string> check_numbers(const json& v, std::size_t n, const std::string& key,
                                         bool nulls) {
  if (!v.is_array() || v.size() != n) {
    return "'" + key + "' must be an array of " + std::to_string(n) + " numbers";
  }
  for (std::size_t k = 0; k < n; ++k) {
    if (v[k].is_number() || (nulls && v[k].is_null())) continue;
    return "'" + key + "[" + std::to_string(k) + "]' must be a number" + (nulls ? " or null" : "");
  }
  return std::nullopt;
}

/// Checks each item of an array of objects with its required and optional keys.
template <typename Check>
std::optional<std::string> check_items(const json& doc, const std::string& key, Check check) {
  const json& list = doc[key];
  if (!list.is_array()) return "'" + key + "' must be an array";
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string where = key + "[" + std::to_string(i) + "]";
    if (!list[i].is_object()) return "'" + where + "' must be an object";
    if (auto problem = check(list[i], where)) return problem;
  }
  return std::nullopt;
}

}  // namespace

std::string command_message(Command command, std::string_view target_team) {
  return with_nul(
      json{{"command", std::string(command_name(command))}, {"targetTeam", target_team}});
}

std::string error_message(std::string_view text) {
  return with_nul(json{{"type", "error"}, {"message", text}});
}

void MessageSplitter::feed(const char* data, std::size_t size) {
  if (start_ > 0 && start_ == buffer_.size()) {
    buffer_.clear();
    start_ = 0;
  }
  buffer_.append(data, size);
}

MessageSplitter::Status MessageSplitter::next(std::string& out) {
  const std::size_t nul = buffer_.find('\0', start_);
  if (nul == std::string::npos) {
    if (buffer_.size() - start_ > kMaxMessageBytes) return Status::kTooLong;
    if (start_ > kMaxMessageBytes) {  // keep the buffer from growing with consumed bytes
      buffer_.erase(0, start_);
      start_ = 0;
    }
    return Status::kNeedMore;
  }
  if (nul - start_ > kMaxMessageBytes) return Status::kTooLong;
  out.assign(buffer_, start_, nul - start_);
  start_ = nul + 1;
  return Status::kMessage;
}

std::optional<std::string> check_worldstate(std::string_view text) {
  const json doc = json::parse(text.begin(), text.end(), nullptr, /*allow_exceptions=*/false);
  if (doc.is_discarded()) return "not valid JSON";
  if (!doc.is_object()) return "not a JSON object";
  for (const char* key :
       {"type", "teamName", "intention", "robots", "balls", "obstacles", "ageMs"}) {
    if (!doc.contains(key)) return std::string("missing key '") + key + "'";
  }
  if (!doc["type"].is_string() || doc["type"].get<std::string>() != "worldstate") {
    return "'type' must be \"worldstate\"";
  }
  if (!doc["teamName"].is_string()) return "'teamName' must be a string";
  if (!doc["intention"].is_string()) return "'intention' must be a string";
  if (!doc["ageMs"].is_number() || doc["ageMs"].get<double>() < 0.0) {
    return "'ageMs' must be a number >= 0";
  }
  if (auto p = check_items(doc, "robots",
                           [](const json& r, const std::string& at) -> std::optional<std::string> {
                             if (!r.contains("id")) return "missing key '" + at + ".id'";
                             if (!r["id"].is_number_integer())
                               return "'" + at + ".id' must be an integer";
                             if (!r.contains("pose")) return "missing key '" + at + ".pose'";
                             if (auto q = check_numbers(r["pose"], 3, at + ".pose", true)) return q;
                             for (const char* k : {"targetPose", "velocity"}) {
                               if (r.contains(k)) {
                                 if (auto q = check_numbers(r[k], 3, at + "." + k, true)) return q;
                               }
                             }
                             if (r.contains("intention") && !r["intention"].is_string()) {
                               return "'" + at + ".intention' must be a string";
                             }
                             if (r.contains("batteryLevel") && !r["batteryLevel"].is_number()) {
                               return "'" + at + ".batteryLevel' must be a number";
                             }
                             if (r.contains("ballEngaged") && !r["ballEngaged"].is_number() &&
                                 !r["ballEngaged"].is_boolean()) {
                               return "'" + at + ".ballEngaged' must be 0 or 1";
                             }
                             return std::nullopt;
                           })) {
    return p;
  }
  auto confidence = [](const json& o, const std::string& at) -> std::optional<std::string> {
    if (!o.contains("confidence")) return std::nullopt;
    const json& c = o["confidence"];
    if (!c.is_number() || c.get<double>() < 0.0 || c.get<double>() > 1.0) {
      return "'" + at + ".confidence' must be a number in [0, 1]";
    }
    return std::nullopt;
  };
  if (auto p = check_items(doc, "balls",
                           [&](const json& b, const std::string& at) -> std::optional<std::string> {
                             if (!b.contains("position"))
                               return "missing key '" + at + ".position'";
                             if (auto q = check_numbers(b["position"], 3, at + ".position", true))
                               return q;
                             if (b.contains("velocity")) {
                               if (auto q = check_numbers(b["velocity"], 3, at + ".velocity", true))
                                 return q;
                             }
                             return confidence(b, at);
                           })) {
    return p;
  }
  return check_items(doc, "obstacles",
                     [&](const json& o, const std::string& at) -> std::optional<std::string> {
                       if (!o.contains("position")) return "missing key '" + at + ".position'";
                       if (auto q = check_numbers(o["position"], 2, at + ".position", false)) {
                         return q;
                       }
                       if (o.contains("velocity")) {
                         if (auto q = check_numbers(o["velocity"], 2, at + ".velocity", true)) {
                           return q;
                         }
                       }
                       if (o.contains("radius") && !o["radius"].is_number()) {
                         return "'" + at + ".radius' must be a number";
                       }
                       return confidence(o, at);
                     });
}

}  // namespace midsize::referee::refbox
