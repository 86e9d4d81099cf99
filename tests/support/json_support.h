#pragma once

#include <nlohmann/json.hpp>

#include <string>

namespace flotilla::testing {

// The number `key` holds in a one-line JSON object (a process's --json output), or -1 when
// the line is not JSON or has no such number.
inline double JsonField(const nlohmann::json& j, const std::string& key) {
  if (!j.is_object()) return -1;
  auto it = j.find(key);
  if (it == j.end()) return -1;
  if (it->is_boolean()) return it->get<bool>() ? 1 : 0;
  return it->is_number() ? it->get<double>() : -1;
}
inline double JsonField(const std::string& line, const std::string& key) {
  return JsonField(nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false), key);
}

}  // namespace flotilla::testing
