// `flotilla soak`: a `flotilla train` run under chaos (kills, a cut link) in network
// namespaces, then the books: every acknowledged transition in the learner, the policy
// against the target.
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "common/log.h"
#include "common/stop_signal.h"
#include "common/subprocess.h"
#include "tools/chaos/chaos_schedule.h"
#include "tools/chaos/soak_account.h"
#include "tools/cli/commands.h"
#include "tools/netns/netns_hosts.h"
#include "tools/process/process_setup.h"

namespace flotilla::tools {
namespace {

using Clock = std::chrono::steady_clock;

struct SoakFlags {
  std::string config;
  std::string run_dir;
  double minutes = 15;
  int actors = 3;
  uint64_t seed = 1;
  uint64_t chaos_seed = 1;
  int learner_kills = 2;
  int learners = 1;
  double cut_s = 10;
  int eval_episodes = 500;
  bool require_target = true;
  double target_success = 0.9, target_usv_collisions = 0.05;
  bool json = false;
};

// The learners (by rank) and the actors `flotilla train` (pid `train`) started, by /proc.
struct Children {
  std::map<int, pid_t> learners;
  std::map<int, pid_t> actors;
};

std::vector<std::string> CmdLine(const std::string& proc) {
  std::ifstream in(proc + "/cmdline", std::ios::binary);
  std::vector<std::string> words;
  for (std::string w; std::getline(in, w, '\0');) words.push_back(w);
  return words;
}

bool EndsWith(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

Children FindChildren(pid_t train) {
  Children c;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator("/proc", ec)) {
    const std::string name = entry.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream stat(entry.path() / "stat");
    std::string text((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
    const size_t paren = text.rfind(')');
    if (paren == std::string::npos) continue;
    std::istringstream rest(text.substr(paren + 1));
    std::string state;
    pid_t ppid = 0;
    rest >> state >> ppid;
    if (ppid != train) continue;
    const std::vector<std::string> words = CmdLine(entry.path().string());
    if (words.empty()) continue;
    const pid_t pid = static_cast<pid_t>(std::stol(name));
    if (EndsWith(words[0], "flotilla-learner")) {
      int rank = 0;
      for (size_t i = 0; i + 1 < words.size(); ++i) {
        if (words[i] == "--rank") rank = std::stoi(words[i + 1]);
      }
      c.learners[rank] = pid;
    }
    if (!EndsWith(words[0], "flotilla-actor")) continue;
    for (size_t i = 0; i + 1 < words.size(); ++i) {
      if (words[i] == "--actor-id") c.actors[std::stoi(words[i + 1])] = pid;
    }
  }
  return c;
}

// One `flotilla eval --json` line for `what` (--policy FILE or --controller apf).
Result<nlohmann::json> Evaluate(const std::vector<std::string>& what, const std::string& scenario,
                                int episodes) {
  std::vector<std::string> argv = {SelfExecutable(), "eval",       "--config",
                                   scenario,         "--episodes", std::to_string(episodes),
                                   "--seed",         "1",          "--json"};
  argv.insert(argv.end(), what.begin(), what.end());
  auto p = Subprocess::Spawn(argv, /*capture_stdout=*/true);
  if (!p.ok()) return p.status();
  const std::string out = p.value().ReadAll();
  if (int code = p.value().Wait(); code != 0) {
    return Status::Error("flotilla eval exited " + std::to_string(code));
  }
  const nlohmann::json j = nlohmann::json::parse(out, nullptr, false);
  if (!j.is_object()) return Status::Error("flotilla eval printed no JSON: " + out);
  return j;
}

class Soak {
 public:
  explicit Soak(const SoakFlags& f) : f_(f) {}
  int Run(const StopSignal& stop);

 private:
  bool Apply(const ChaosEvent& e, pid_t train);
  void Say(const std::string& line) {
    std::printf("[soak %6.1fs] %s\n", Elapsed(), line.c_str());
    std::fflush(stdout);
  }
  double Elapsed() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }

  const SoakFlags& f_;
  std::unique_ptr<NetnsHosts> hosts_;
  Clock::time_point start_ = Clock::now();
  std::vector<std::string> done_;  // what was done, for the report
};

bool Soak::Apply(const ChaosEvent& e, pid_t train) {
  using K = ChaosEvent::Kind;
  if (e.kind == K::kCutLink || e.kind == K::kRestoreLink) {
    if (Status s = hosts_->SetLink(2, e.kind == K::kRestoreLink); !s.ok()) {
      Say("link change failed: " + s.message());
    }
    done_.push_back(e.Describe());
    return true;
  }
  const Children c = FindChildren(train);
  const std::map<int, pid_t>& of = e.kind == K::kKillLearner ? c.learners : c.actors;
  const int which = e.kind == K::kKillLearner ? e.rank : e.actor;
  const pid_t pid = of.count(which) ? of.at(which) : 0;
  if (pid == 0) return false;  // (re)starting just now: try again shortly
  ::kill(pid, SIGKILL);
  done_.push_back(e.Describe() + " (pid " + std::to_string(pid) + ")");
  return true;
}

int Soak::Run(const StopSignal& stop) {
  if (std::string why = NetnsHosts::Unavailable(); !why.empty()) {
    log::Error("soak: needs network namespaces for the cut link: {}", why);
    return kExitFailure;
  }
  auto loaded = LoadRun(f_.config, {});
  if (!loaded.ok()) return log::Fail(loaded.status());
  std::error_code ec;
  std::filesystem::create_directories(f_.run_dir + "/netns", ec);
  if (ec) return log::Fail(Status::Io(f_.run_dir + ": cannot create: " + ec.message()));
  auto hosts = NetnsHosts::Create(2, f_.run_dir + "/netns");
  if (!hosts.ok()) return log::Fail(hosts.status());
  hosts_ = std::move(hosts).value();
  const int cut_actor = f_.actors;  // the last actor runs on host 2, whose link is cut
  std::string wrap = std::to_string(cut_actor) + ":";
  for (const std::string& w : hosts_->Wrapper(2)) wrap += w + " ";
  char minutes[32];
  std::snprintf(minutes, sizeof(minutes), "%.3f", f_.minutes);
  const std::vector<std::string> train = {SelfExecutable(), "train",
                                          "--config",       f_.config,
                                          "--actors",       std::to_string(f_.actors),
                                          "--learners",     std::to_string(f_.learners),
                                          "--minutes",      minutes,
                                          "--run-dir",      f_.run_dir,
                                          "--seed",         std::to_string(f_.seed),
                                          "--actor-wrap",   wrap};
  ChaosPlan plan;
  plan.learners = f_.learners;
  plan.duration_s = f_.minutes * 60;
  plan.actors = f_.actors;
  plan.learner_kills = f_.learner_kills;
  plan.cut_s = f_.cut_s;
  plan.seed = f_.chaos_seed;
  const std::vector<ChaosEvent> events = PlanChaos(plan);
  Say("flotilla train of " + f_.config + " with " + std::to_string(f_.learners) +
      " learner(s) and " + std::to_string(f_.actors) + " actors for " + minutes + " min in " +
      f_.run_dir + " (actor " + std::to_string(cut_actor) + " on a second namespace host); " +
      std::to_string(events.size()) + " chaos events planned");
  auto proc = hosts_->Spawn(1, train, /*capture_stdout=*/true);
  if (!proc.ok()) return log::Fail(proc.status());
  Subprocess& t = proc.value();
  std::ofstream train_log(f_.run_dir + "/train.log");
  start_ = Clock::now();
  size_t next = 0;
  bool forwarded = false;
  while (!t.at_eof()) {
    if (stop.stopped() && !forwarded) {
      t.Signal(SIGTERM);  // train stops its learner (checkpoint) and actors
      forwarded = true;
      next = events.size();  // no more chaos
    }
    while (std::optional<std::string> line = t.ReadLine(std::chrono::milliseconds(200))) {
      train_log << *line << "\n";
    }
    train_log.flush();
    while (next < events.size() && events[next].at_s <= Elapsed()) {
      if (!Apply(events[next], t.pid())) {
        if (Elapsed() - events[next].at_s < 15) break;  // retry on the next pass
        Say("skipped (no such process for 15 s): " + events[next].Describe());
      } else {
        Say(done_.back());
      }
      ++next;
    }
  }
  const int train_exit = t.Wait();
  Say("flotilla train exited " + std::to_string(train_exit));
  if (train_exit != 0) {
    log::Error("soak: flotilla train failed (exit {}); see {}/train.log", train_exit, f_.run_dir);
    return kExitFailure;
  }
  Result<SoakAccount> account = AccountSoak(f_.run_dir);
  if (!account.ok()) return log::Fail(account.status());
  const SoakAccount& a = account.value();
  std::printf("\n%-8s %-18s %-6s %10s %10s %10s %10s %6s\n", "actor", "life", "end", "sent",
              "acked", "learner", "unacked", "gaps");
  for (const LifeAccount& l : a.lives) {
    std::printf("%-8u %-18llx %-6s %10llu %10llu %10llu %10llu %6llu\n", l.actor_id,
                static_cast<unsigned long long>(l.incarnation), l.clean_exit ? "exit" : "killed",
                static_cast<unsigned long long>(l.sent), static_cast<unsigned long long>(l.acked),
                static_cast<unsigned long long>(l.in_learner),
                static_cast<unsigned long long>(l.unacked()),
                static_cast<unsigned long long>(l.gaps));
  }
  std::printf(
      "\nacknowledged %llu transitions, the learner holds %llu; killed lives %d held %llu "
      "unacknowledged at their last status, the lives that exited %llu at the end\n",
      static_cast<unsigned long long>(a.acked), static_cast<unsigned long long>(a.in_learner),
      a.killed_lives, static_cast<unsigned long long>(a.unacked_at_kills),
      static_cast<unsigned long long>(a.unacked_at_end));
  std::printf("learner lives %d: batches rejected %llu, written again and held already %llu\n",
              a.learner_lives, static_cast<unsigned long long>(a.rejected),
              static_cast<unsigned long long>(a.duplicates));
  std::vector<std::string> problems = a.problems;
  const std::string scenario = loaded.value().experiment.scenario_path;
  auto learned = Evaluate({"--policy", f_.run_dir + "/policy.pb"}, scenario, f_.eval_episodes);
  auto apf = Evaluate({"--controller", "apf"}, scenario, f_.eval_episodes);
  if (!learned.ok() || !apf.ok()) {
    return log::Fail(learned.ok() ? apf.status() : learned.status());
  }
  const double success = learned.value().value("success_rate", 0.0);
  const double usv = learned.value().value("usv_collision_rate", 1.0);
  std::printf("policy on %d episodes: success %.3f, USV collisions %.3f (APF %.3f, %.3f)\n",
              f_.eval_episodes, success, usv, apf.value().value("success_rate", 0.0),
              apf.value().value("usv_collision_rate", 1.0));
  const bool target = success >= f_.target_success && usv <= f_.target_usv_collisions;
  if (!target && f_.require_target) {
    problems.push_back(
        "the policy misses the target (success >= " + std::to_string(f_.target_success) +
        ", USV collisions <= " + std::to_string(f_.target_usv_collisions) + ")");
  }
  std::printf("chaos done: %zu events\n", done_.size());
  for (const std::string& d : done_) std::printf("  %s\n", d.c_str());
  for (const std::string& p : problems) std::printf("PROBLEM: %s\n", p.c_str());
  if (f_.json) {
    nlohmann::ordered_json j = {{"run_dir", f_.run_dir},
                                {"minutes", f_.minutes},
                                {"events", done_.size()},
                                {"lives", a.lives.size()},
                                {"killed_lives", a.killed_lives},
                                {"acked", a.acked},
                                {"in_learner", a.in_learner},
                                {"unacked_at_kills", a.unacked_at_kills},
                                {"unacked_at_end", a.unacked_at_end},
                                {"learners", f_.learners},
                                {"learner_lives", a.learner_lives},
                                {"rejected", a.rejected},
                                {"duplicates", a.duplicates},
                                {"success_rate", success},
                                {"usv_collision_rate", usv},
                                {"target_met", target},
                                {"problems", problems}};
    std::printf("%s\n", j.dump().c_str());
  }
  std::fflush(stdout);
  return problems.empty() ? kExitOk : kExitFailure;
}

}  // namespace

void AddSoakCommand(CLI::App& app, int* exit_code) {
  auto f = std::make_shared<SoakFlags>();
  CLI::App* cmd = app.add_subcommand(
      "soak",
      "Chaos soak (root: network namespaces): flotilla train while actors and the learner are "
      "SIGKILLed and an actor host's link is cut; then checks that every acknowledged transition "
      "reached the learner and that the policy meets the target");
  cmd->add_option("--config", f->config, "experiment .textproto")->required();
  cmd->add_option("--run-dir", f->run_dir, "the run folder (must not hold a run)")->required();
  cmd->add_option("--minutes", f->minutes, "length of the training run")
      ->capture_default_str()
      ->check(CLI::Range(0.5, 1440.0));
  cmd->add_option("--actors", f->actors, "actor processes (the last on its own host)")
      ->capture_default_str()
      ->check(CLI::Range(2, 16));
  cmd->add_option("--seed", f->seed, "training seed")->capture_default_str();
  cmd->add_option("--chaos-seed", f->chaos_seed, "seed of the kill timetable")
      ->capture_default_str();
  cmd->add_option("--learner-kills", f->learner_kills, "times the learner is SIGKILLed")
      ->capture_default_str()
      ->check(CLI::Range(0, 10));
  cmd->add_option("--learners", f->learners,
                  "learner processes as one data-parallel group (flotilla train --learners); "
                  "the learner kills take the ranks in turn")
      ->capture_default_str()
      ->check(CLI::Range(1, 16));
  cmd->add_option("--cut-seconds", f->cut_s, "length of the one link cut (0: none)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 600.0));
  cmd->add_option("--eval-episodes", f->eval_episodes, "evaluation episodes at the end")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--require-target", f->require_target,
                  "fail when the policy misses success >= 0.9 and USV collisions <= 0.05")
      ->capture_default_str();
  cmd->add_flag("--json", f->json, "also one JSON line with the results");
  cmd->callback([f, exit_code] {
    StopSignal stop;
    if (std::filesystem::exists(f->run_dir + "/checkpoint")) {
      *exit_code = log::Fail(
          Status::BadInput(f->run_dir + " holds a run already: choose another --run-dir"));
      return;
    }
    if (f->learners > f->actors) {
      *exit_code = log::Fail(Status::BadInput(
          "--learners " + std::to_string(f->learners) + " needs at least as many --actors (" +
          std::to_string(f->actors) + "): each rank trains on its actors' shard"));
      return;
    }
    *exit_code = Soak(*f).Run(stop);
  });
}

}  // namespace flotilla::tools
