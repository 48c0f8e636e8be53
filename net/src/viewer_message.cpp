#include "midsize/net/viewer_message.hpp"

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

namespace midsize::net {
namespace {

using json = nlohmann::json;

/// A finite number at `key` of `object`, or the reason it is not one.
bool read_number(const json& object, const char* key, double& out, std::string& why) {
  const auto it = object.find(key);
  if (it == object.end()) {
    why = std::string("'") + key + "' is missing";
    return false;
  }
  if (!it->is_number()) {
    why = std::string("'") + key + "' must be a number";
    return false;
  }
  out = it->get<double>();
  if (!std::isfinite(out)) {
    why = std::string("'") + key + "' must be finite";
    return false;
  }
  return true;
}

bool read_count(const json& object, const char* key, std::uint64_t max, std::uint64_t& out,
                std::string& why) {
  const auto it = object.find(key);
  if (it == object.end()) {
    why = std::string("'") + key + "' is missing";
    return false;
  }
  if (!it->is_number_unsigned() || it->get<std::uint64_t>() > max) {
    why = std::string("'") + key + "' must be a whole number 0 .. " + std::to_string(max);
    return false;
  }
  out = it->get<std::uint64_t>();
  return true;
}

bool only_keys(const json& object, std::initializer_list<const char*> keys, const char* what,
               std::string& why) {
  for (const auto& [key, value] : object.items()) {
    bool known = false;
    for (const char* k : keys) known = known || key == k;
    if (!known) {
      why = std::string(what) + ": unknown key '" + key.substr(0, 40) + "'";
      return false;
    }
  }
  return true;
}

/// The one request inside "control", or the reason it is not one.
bool read_control(const json& c, v1::ControlRequest& req, std::string& why) {
  if (!c.is_object() || c.size() != 1) {
    why = "'control' must be an object with exactly one request (pause, resume, step, speed, "
          "seek, place_ball, place_robot)";
    return false;
  }
  // (not a structured binding: clang 14 cannot capture one in the lambda below)
  const auto first = c.items().begin();
  const std::string name = first.key();
  const json& value = first.value();
  auto flag = [&](auto set) {
    if (!value.is_boolean() || !value.get<bool>()) {
      why = "'" + name + "' must be true";
      return false;
    }
    set();
    return true;
  };
  if (name == "pause") return flag([&] { req.set_pause(true); });
  if (name == "resume") return flag([&] { req.set_resume(true); });
  if (name == "step") {
    if (!value.is_number_unsigned() || value.get<std::uint64_t>() < 1 ||
        value.get<std::uint64_t>() > 100000) {
      why = "'step' must be a whole number of cycles 1 .. 100000";
      return false;
    }
    req.set_step_cycles(static_cast<std::uint32_t>(value.get<std::uint64_t>()));
    return true;
  }
  if (name == "speed" || name == "seek") {
    if (!value.is_number() || !std::isfinite(value.get<double>())) {
      why = "'" + name + "' must be a finite number";
      return false;
    }
    if (name == "speed") {
      req.set_speed(value.get<double>());
    } else {
      req.set_seek_s(value.get<double>());
    }
    return true;
  }
  if (name == "place_ball") {
    double x = 0, y = 0;
    if (!value.is_object()) {
      why = "'place_ball' must be {\"x\": m, \"y\": m}";
      return false;
    }
    if (!only_keys(value, {"x", "y"}, "place_ball", why) || !read_number(value, "x", x, why) ||
        !read_number(value, "y", y, why)) {
      return false;
    }
    req.mutable_place_ball()->mutable_position()->set_x(x);
    req.mutable_place_ball()->mutable_position()->set_y(y);
    return true;
  }
  if (name == "place_robot") {
    if (!value.is_object()) {
      why = "'place_robot' must be {\"team\", \"number\", \"x\", \"y\", \"deg\"}";
      return false;
    }
    std::uint64_t team = 0, number = 0;
    double x = 0, y = 0, deg = 0;
    if (!only_keys(value, {"team", "number", "x", "y", "deg"}, "place_robot", why) ||
        !read_count(value, "team", 1, team, why) || !read_count(value, "number", 99, number, why) ||
        !read_number(value, "x", x, why) || !read_number(value, "y", y, why) ||
        !read_number(value, "deg", deg, why)) {
      return false;
    }
    v1::RobotStateMsg* r = req.mutable_place_robot();
    r->set_team(static_cast<std::uint32_t>(team));
    r->set_number(static_cast<std::uint32_t>(number));
    r->mutable_pose()->set_x(x);
    r->mutable_pose()->set_y(y);
    r->mutable_pose()->set_theta(deg * M_PI / 180.0);
    return true;
  }
  why = "unknown control request '" + name.substr(0, 40) +
        "' (pause, resume, step, speed, seek, place_ball, place_robot)";
  return false;
}

}  // namespace

ViewerMessage decode_viewer_message(std::string_view text) {
  if (text.size() > kMaxViewerMessageBytes) {
    return ViewerMessageError{"message of " + std::to_string(text.size()) +
                              " bytes; the limit is " + std::to_string(kMaxViewerMessageBytes)};
  }
  const json j = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return ViewerMessageError{"not JSON"};
  if (!j.is_object()) return ViewerMessageError{"a message must be a JSON object"};
  std::string why;
  if (j.contains("ack")) {
    ViewerAck ack;
    if (!only_keys(j, {"ack"}, "ack message", why) ||
        !read_count(j, "ack", std::numeric_limits<std::uint64_t>::max(), ack.frame, why)) {
      return ViewerMessageError{why};
    }
    return ack;
  }
  if (j.contains("control")) {
    ViewerControl c;
    if (!only_keys(j, {"control", "id", "token"}, "control message", why)) {
      return ViewerMessageError{why};
    }
    if (j.contains("id") &&
        !read_count(j, "id", std::numeric_limits<std::uint32_t>::max(), c.id, why)) {
      return ViewerMessageError{why};
    }
    if (j.contains("token")) {
      if (!j["token"].is_string() || j["token"].get_ref<const std::string&>().size() > 256) {
        return ViewerMessageError{"'token' must be a string of at most 256 characters"};
      }
      c.token = j["token"].get<std::string>();
    }
    if (!read_control(j["control"], c.request, why)) return ViewerMessageError{why};
    return c;
  }
  return ViewerMessageError{"a message is {\"ack\": N} or {\"control\": {...}, \"token\": ..., \"id\": N}"};
}

}  // namespace midsize::net
