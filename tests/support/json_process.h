#pragma once

#include <signal.h>

#include <chrono>
#include <functional>
#include <nlohmann/json.hpp>

#include "common/subprocess.h"

namespace flotilla::testing {

// A process started with captured stdout and --json, with the newest JSON line it printed.
class JsonProcess {
 public:
  explicit JsonProcess(Subprocess p) : p_(std::move(p)) {}

  // Reads lines until pred holds for one (then it is last()) or `within` passes.
  bool WaitFor(const std::function<bool(const nlohmann::json&)>& pred,
               std::chrono::seconds within) {
    const auto deadline = std::chrono::steady_clock::now() + within;
    while (std::chrono::steady_clock::now() < deadline && !p_.at_eof()) {
      auto line = p_.ReadLine(std::chrono::milliseconds(200));
      if (!line) continue;
      nlohmann::json j = nlohmann::json::parse(*line, nullptr, /*allow_exceptions=*/false);
      if (!j.is_object()) continue;
      last_ = j;
      if (pred(last_)) return true;
    }
    return false;
  }
  // Reads the lines already printed, without waiting: last() is then the newest.
  void ReadAvailable() {
    while (auto line = p_.ReadLine(std::chrono::milliseconds(0))) {
      nlohmann::json j = nlohmann::json::parse(*line, nullptr, /*allow_exceptions=*/false);
      if (j.is_object()) last_ = j;
    }
  }
  // Reads to the end and waits for the exit; returns the exit code.
  int Finish() {
    WaitFor([](const nlohmann::json&) { return false; }, std::chrono::seconds(60));
    return p_.Wait();
  }
  void Signal(int sig) { p_.Signal(sig); }
  const nlohmann::json& last() const { return last_; }

 private:
  Subprocess p_;
  nlohmann::json last_ = nlohmann::json::object();
};

// The unsigned number `key` holds in j, or 0.
inline uint64_t U(const nlohmann::json& j, const char* key) {
  auto it = j.find(key);
  return it == j.end() || !it->is_number() ? 0 : it->get<uint64_t>();
}

// The learner's ingest record of one actor in one of its --json lines, or an empty object.
inline nlohmann::json ActorIngest(const nlohmann::json& learner_line, uint32_t actor_id) {
  for (const nlohmann::json& a : learner_line.value("actors", nlohmann::json::array())) {
    if (a.value("actor_id", 0u) == actor_id) return a;
  }
  return nlohmann::json::object();
}

}  // namespace flotilla::testing
