#pragma once

#include <chrono>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "idl/messages.h"

namespace flotilla::tools {

// What `flotilla top` knows of every process it hears on the status topics: the newest
// ActorStatus of each actor and LearnerStatus of each learner, with when it arrived. A
// process not heard from for `gone_after` is shown gone (its last figures kept). Data path:
// status samples -> Observe() -> Table() for the screen, JsonLines() for --once --json.
class FleetView {
 public:
  using Clock = std::chrono::steady_clock;

  explicit FleetView(Clock::duration gone_after) : gone_after_(gone_after) {}

  void Observe(const flotilla_msg_ActorStatus& s, Clock::time_point now);
  void Observe(const flotilla_msg_LearnerStatus& s, Clock::time_point now);

  // The screen: one row per learner, one per actor, a totals line.
  std::string Table(Clock::time_point now) const;
  // One JSON object per learner and per actor ("role": "learner" | "actor"), then one with
  // "role": "totals".
  std::vector<std::string> JsonLines(Clock::time_point now) const;

  int actors_alive(Clock::time_point now) const;

 private:
  struct Actor {
    std::string run, host;
    int32_t pid = 0;
    uint32_t actor_id = 0;
    flotilla_msg_ActorStatus s{};  // string fields not kept (run, host above)
    Clock::time_point seen;
  };
  struct Learner {
    std::string run, host;
    int32_t pid = 0;
    flotilla_msg_LearnerStatus s{};
    Clock::time_point seen;
  };
  bool Alive(Clock::time_point seen, Clock::time_point now) const {
    return now - seen < gone_after_;
  }
  // Heard from lately, and its last status was not its final one.
  bool ActorAlive(const Actor& a, Clock::time_point now) const {
    return !a.s.stopping && Alive(a.seen, now);
  }
  // The policy version of the run's newest live learner (0 if none is heard).
  uint64_t LearnerVersion(const std::string& run, Clock::time_point now) const;

  const Clock::duration gone_after_;
  std::map<std::tuple<std::string, uint32_t>, Actor> actors_;                  // (run, actor_id)
  std::map<std::tuple<std::string, std::string, int32_t>, Learner> learners_;  // (run, host, pid)
};

}  // namespace flotilla::tools
