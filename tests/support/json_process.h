#pragma once

#include <signal.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>
#include <vector>

#include "common/subprocess.h"

namespace flotilla::testing {

// A process started with captured stdout and --json, with the newest JSON line it printed.
// A thread reads its stdout from the start: a test that waits on another process meanwhile
// must not leave this one blocked on a full pipe (a learner's status, acks included, would
// stop with it).
class JsonProcess {
 public:
  explicit JsonProcess(Subprocess p) : p_(std::move(p)), reader_([this] { Read(); }) {}
  ~JsonProcess() { StopReading(); }
  JsonProcess(const JsonProcess&) = delete;
  JsonProcess& operator=(const JsonProcess&) = delete;

  // Takes lines in order until pred holds for one (then it is last()) or `within` passes.
  bool WaitFor(const std::function<bool(const nlohmann::json&)>& pred,
               std::chrono::seconds within) {
    const auto deadline = std::chrono::steady_clock::now() + within;
    std::unique_lock<std::mutex> lock(mu_);
    for (;;) {
      while (next_ < lines_.size()) {
        last_ = lines_[next_++];
        if (pred(last_)) return true;
      }
      if (eof_) return false;
      if (!cv_.wait_until(lock, deadline, [this] { return next_ < lines_.size() || eof_; })) {
        return false;
      }
    }
  }
  // Takes the lines already printed, without waiting: last() is then the newest.
  void ReadAvailable() {
    std::lock_guard<std::mutex> lock(mu_);
    if (next_ < lines_.size()) last_ = lines_.back();
    next_ = lines_.size();
  }
  // Reads to the end and waits for the exit; returns the exit code.
  int Finish() {
    WaitFor([](const nlohmann::json&) { return false; }, std::chrono::seconds(60));
    StopReading();
    return p_.Wait();
  }
  void Signal(int sig) { p_.Signal(sig); }
  pid_t pid() const { return p_.pid(); }
  const nlohmann::json& last() const { return last_; }

 private:
  void StopReading() {
    stop_ = true;
    if (reader_.joinable()) reader_.join();
  }
  void Read() {
    while (!stop_ && !p_.at_eof()) {
      auto line = p_.ReadLine(std::chrono::milliseconds(100));
      if (!line) continue;
      nlohmann::json j = nlohmann::json::parse(*line, nullptr, /*allow_exceptions=*/false);
      if (!j.is_object()) continue;
      std::lock_guard<std::mutex> lock(mu_);
      lines_.push_back(std::move(j));
      cv_.notify_all();
    }
    std::lock_guard<std::mutex> lock(mu_);
    eof_ = true;
    cv_.notify_all();
  }

  Subprocess p_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::vector<nlohmann::json> lines_;  // guarded by mu_: every JSON line so far
  size_t next_ = 0;                    // guarded by mu_: the first line not yet taken
  bool eof_ = false;                   // guarded by mu_
  std::atomic<bool> stop_{false};
  nlohmann::json last_ = nlohmann::json::object();
  std::thread reader_;  // last: it starts once the members above exist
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
