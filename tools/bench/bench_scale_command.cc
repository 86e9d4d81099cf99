// `flotilla bench scale`: transitions per second reaching one learner from 1, 2, 4, 8 actor
// processes at full speed, on this box or spread over namespace hosts.
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/log.h"
#include "common/subprocess.h"
#include "tools/cli/commands.h"
#include "tools/netns/netns_hosts.h"
#include "tools/process/process_setup.h"

namespace flotilla::tools {
namespace {

using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

struct BenchScaleFlags {
  std::string scenario = "deploy/configs/paper_2usv.textproto";
  std::vector<int> actors = {1, 2, 4, 8};
  int envs = 64;
  int batch = 1024;
  double warmup_s = 5;
  double seconds = 15;
  bool netns = false;
  bool json = false;
};

struct Point {
  int actors = 0;
  double transitions_per_s = 0, updates_per_s = 0, lag_mean = 0, actor_steps_per_s = 0;
  uint64_t rejected = 0, gaps = 0, dropped = 0;
  int actors_heard = 0;
};

// The newest JSON object p printed: everything already there, and what comes within
// `timeout`.
json Latest(Subprocess& p, std::chrono::milliseconds timeout, json last) {
  const auto deadline = Clock::now() + timeout;
  while (true) {
    const bool waiting = Clock::now() < deadline;
    auto line = p.ReadLine(waiting ? std::chrono::milliseconds(50) : std::chrono::milliseconds(0));
    if (!line) {
      if (!waiting || p.at_eof()) return last;
      continue;
    }
    json j = json::parse(*line, nullptr, /*allow_exceptions=*/false);
    if (j.is_object()) last = j;
  }
}

Result<Point> MeasureOne(const BenchScaleFlags& f, int n, const std::string& dir) {
  const std::string exp = dir + "/experiment.textproto";
  // Actors at full speed, and a learner that never asks them to slow down: what is
  // measured is how much data one learner takes in while it trains.
  std::ofstream(exp) << "name: \"scale\"\n"
                     << "scenario_file: \"" << std::filesystem::absolute(f.scenario).string()
                     << "\"\n"
                     << "actor { envs: " << f.envs << " exploration { warmup_steps: 1000 } }\n"
                     << "learner { min_size_to_sample: 5000 error_buffer: 1e15 "
                     << "trainer { batch_size: " << f.batch << " } eval_every: 1000000 "
                     << "checkpoint_every: 0 }\n";
  const std::string run = "scale-" + std::to_string(getpid()) + "-" + std::to_string(n);
  const std::string domain = std::to_string(1 + getpid() % 200);
  std::unique_ptr<NetnsHosts> hosts;
  if (f.netns) {
    auto h = NetnsHosts::Create(3, dir);
    if (!h.ok()) return h.status();
    hosts = std::move(h).value();
  }
  // The processes' log lines go to a file in `dir`, not over the table.
  auto spawn = [&](int host, const std::vector<std::string>& argv) {
    std::string cmd = "exec";
    for (const std::string& a : argv) cmd += " '" + a + "'";
    const std::vector<std::string> sh = {"/bin/sh", "-c", cmd + " 2>>'" + dir + "/stderr.log'"};
    return hosts ? hosts->Spawn(host, sh, true) : Subprocess::Spawn(sh, true);
  };
  auto learner = spawn(1, {SiblingExecutable("flotilla-learner"), "--config", exp, "--run", run,
                           "--run-dir", dir + "/run", "--domain", domain, "--json"});
  if (!learner.ok()) return learner.status();
  std::vector<Subprocess> actors;
  for (int a = 1; a <= n; ++a) {
    auto p =
        spawn(2 + (a - 1) % 2, {SiblingExecutable("flotilla-actor"), "--config", exp, "--run", run,
                                "--actor-id", std::to_string(a), "--domain", domain, "--json"});
    if (!p.ok()) return p.status();
    actors.push_back(std::move(p).value());
  }
  // Until every actor's data arrives and training runs, then the warm-up, then the window.
  json l = json::object();
  const auto give_up = Clock::now() + std::chrono::seconds(60);
  while (Clock::now() < give_up &&
         (l.value("actors_alive", 0) < n || l.value("updates", int64_t{0}) == 0)) {
    l = Latest(learner.value(), std::chrono::milliseconds(200), l);
  }
  if (l.value("actors_alive", 0) < n) {
    return Status::Error("only " + std::to_string(l.value("actors_alive", 0)) + " of " +
                         std::to_string(n) + " actors reached the learner within 60 s");
  }
  l = Latest(learner.value(), std::chrono::milliseconds(static_cast<int>(f.warmup_s * 1000)), l);
  const json first = l;
  l = Latest(learner.value(), std::chrono::milliseconds(static_cast<int>(f.seconds * 1000)), l);
  Point p;
  p.actors = n;
  const double dt = l.value("wall_s", 0.0) - first.value("wall_s", 0.0);
  if (dt > 0) {
    p.transitions_per_s = (l.value("transitions", 0.0) - first.value("transitions", 0.0)) / dt;
    p.updates_per_s = (l.value("updates", 0.0) - first.value("updates", 0.0)) / dt;
  }
  p.lag_mean = l.value("lag_mean", 0.0);
  p.rejected = l.value("rejected", uint64_t{0});
  p.gaps = l.value("gaps", uint64_t{0});
  p.actors_heard = l.value("actors_alive", 0);
  for (Subprocess& a : actors) {
    const json s = Latest(a, std::chrono::milliseconds(0), json::object());
    p.actor_steps_per_s += s.value("env_steps_per_s", 0.0);
    p.dropped += s.value("transitions_dropped", uint64_t{0});
  }
  for (Subprocess& a : actors) a.Signal(SIGTERM);
  for (Subprocess& a : actors) {
    a.ReadAll();
    a.Wait();
  }
  learner.value().Signal(SIGTERM);
  learner.value().ReadAll();
  learner.value().Wait();
  return p;
}

int RunBenchScale(const BenchScaleFlags& f) {
  if (f.netns) {
    const std::string why = NetnsHosts::Unavailable();
    if (!why.empty()) return log::Fail(Status::BadInput("--netns " + why));
  }
  if (!f.json) {
    std::printf("bench scale: %s, %d envs per actor, batch %d, %s; %.0f s window after %.0f s\n",
                f.scenario.c_str(), f.envs, f.batch,
                f.netns ? "learner in host 1, actors over hosts 2-3 (namespaces)" : "one box",
                f.seconds, f.warmup_s);
    std::printf("%7s %14s %12s %10s %14s %9s %6s %8s\n", "actors", "transitions/s", "updates/s",
                "lag mean", "actor steps/s", "rejected", "gaps", "dropped");
  }
  for (int n : f.actors) {
    char tmpl[] = "/tmp/flotilla_scale_XXXXXX";
    const std::string dir = mkdtemp(tmpl);
    Result<Point> r = MeasureOne(f, n, dir);
    std::filesystem::remove_all(dir);
    if (!r.ok()) return log::Fail(r.status());
    const Point& p = r.value();
    if (f.json) {
      std::cout << json{{"bench", "scale"},
                        {"netns", f.netns},
                        {"actors", p.actors},
                        {"transitions_per_s", p.transitions_per_s},
                        {"updates_per_s", p.updates_per_s},
                        {"lag_mean", p.lag_mean},
                        {"actor_env_steps_per_s", p.actor_steps_per_s},
                        {"rejected", p.rejected},
                        {"gaps", p.gaps},
                        {"dropped", p.dropped}}
                       .dump()
                << std::endl;
    } else {
      std::printf("%7d %14.0f %12.1f %10.1f %14.0f %9llu %6llu %8llu\n", p.actors,
                  p.transitions_per_s, p.updates_per_s, p.lag_mean, p.actor_steps_per_s,
                  static_cast<unsigned long long>(p.rejected),
                  static_cast<unsigned long long>(p.gaps),
                  static_cast<unsigned long long>(p.dropped));
      std::fflush(stdout);
    }
  }
  return kExitOk;
}

}  // namespace

void AddBenchScaleCommand(CLI::App& bench, int* exit_code) {
  auto f = std::make_shared<BenchScaleFlags>();
  CLI::App* c = bench.add_subcommand(
      "scale",
      "transitions/s reaching one learner (real processes) from N actors at full speed, "
      "with its updates/s and policy lag; --netns spreads them over namespace hosts");
  c->add_option("--scenario", f->scenario, "scenario .textproto")->capture_default_str();
  c->add_option("--actors", f->actors, "actor counts to measure")
      ->capture_default_str()
      ->delimiter(',');
  c->add_option("--envs", f->envs, "envs per actor")
      ->capture_default_str()
      ->check(CLI::Range(1, 4096));
  c->add_option("--batch", f->batch, "learner batch size")
      ->capture_default_str()
      ->check(CLI::Range(1, 65536));
  c->add_option("--warmup", f->warmup_s, "seconds after every actor is heard, not measured")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  c->add_option("--seconds", f->seconds, "measured window per point")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  c->add_flag("--netns", f->netns,
              "learner in namespace host 1, actors alternating over hosts 2 and 3 (root)");
  c->add_flag("--json", f->json, "one JSON object per point");
  c->callback([f, exit_code] { *exit_code = RunBenchScale(*f); });
}

}  // namespace flotilla::tools
