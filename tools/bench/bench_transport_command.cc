#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/dds/domain.h"
#include "common/dds/transition_ingest.h"
#include "common/dds/transition_sender.h"
#include "common/experiment.h"
#include "common/log.h"
#include "common/rng.h"
#include "common/rng_streams.h"
#include "common/subprocess.h"
#include "sim/env_spec.h"
#include "sim/scenario.h"
#include "tools/bench/per_second_rate.h"
#include "tools/cli/commands.h"
#include "tools/process/process_setup.h"

namespace flotilla::tools {
namespace {

using Clock = std::chrono::steady_clock;

struct TransportFlags {
  std::string config;
  int actors = 2;
  double seconds = 5.0;
  uint32_t batch_bytes = 0;  // actor.batch_bytes' default (AddBenchTransportCommand)
  uint32_t envs = 0;         // actor.envs' default: how the batches interleave envs
  int domain = -1;           // -1: derived from the process id
  bool json = false;
  bool ddsperf = true;
  std::string security_dir;  // "": plain DDS
};

// What a spawned publisher prints (one JSON line) and the benchmark reads back.
struct PublisherReport {
  uint32_t actor_id = 0;
  uint64_t transitions_sent = 0;
  uint64_t batches_sent = 0;
  uint64_t write_timeouts = 0;
  uint64_t dropped = 0;
  bool drained = false;
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(PublisherReport, actor_id, transitions_sent, batches_sent,
                                   write_timeouts, dropped, drained)

struct PublisherFlags {
  std::string config, run;
  uint32_t domain = 0;
  uint32_t actor_id = 0;
  uint32_t batch_bytes = 0;  // as TransportFlags
  uint32_t envs = 0;
  double seconds = 5.0;
  std::string security_dir;
};

// A batch of plausible, finite random transitions, built once, shaped as an actor's: envs
// added in turn, each row's next_obs the obs of the same env's next row, so it is elided
// as it is on the wire from a real actor (all but the last `envs` rows).
dds::OwnedBatch PrebuiltBatch(const EnvSpec& shape, uint32_t count, uint32_t envs, uint32_t seed) {
  Rng rng(seed, rng_stream::kBenchData);
  dds::OwnedBatch b;
  b.count = count;
  b.policy_version = 1;
  b.num_envs = envs;
  const size_t k = shape.num_agents, row = k * shape.obs_dim;
  std::vector<float> stream((count + envs) * row);
  for (float& x : stream) x = rng.Uniform(-1, 1);
  b.obs.assign(stream.begin(), stream.begin() + count * row);
  b.next_obs.assign(stream.begin() + envs * row, stream.end());
  b.actions.resize(count * k * shape.action_dim);
  b.rewards.resize(count * k);
  for (auto* v : {&b.actions, &b.rewards}) {
    for (float& x : *v) x = rng.Uniform(-1, 1);
  }
  b.terminal.assign(count * k, 0);
  b.truncated.assign(count * k, 0);
  b.ElideNextObs();
  b.Seal();
  return b;
}

// The spawned role: the actor's own sender fed with a pre-built batch, for `seconds`.
int RunPublisher(const PublisherFlags& f) {
  Result<sim::ScenarioConfig> cfg = sim::LoadScenario(f.config);
  if (!cfg.ok()) {
    return log::Fail(cfg.status());
  }
  const EnvSpec shape = sim::MakeEnvSpec(cfg.value());
  auto domain = OpenDomain(f.domain, f.security_dir, "actor");
  if (!domain.ok()) {
    return log::Fail(domain.status());
  }
  auto sender = dds::TransitionSender::Create(domain.value(), f.run, f.actor_id, shape,
                                              /*write_timeout_ms=*/100, size_t{64} << 20);
  if (!sender.ok()) {
    return log::Fail(sender.status());
  }
  dds::TransitionSender& s = *sender.value();
  const auto batch = std::make_shared<const dds::OwnedBatch>(PrebuiltBatch(
      shape, dds::TransitionsPerBatch(shape, f.batch_bytes, f.envs), f.envs, f.actor_id));
  const auto match_deadline = Clock::now() + std::chrono::seconds(20);
  while (!s.learner_matched() && Clock::now() < match_deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const auto end = Clock::now() + std::chrono::duration<double>(f.seconds);
  while (Clock::now() < end) {
    // Keep a few batches queued: the sender, not the queue, is what is measured.
    while (s.counters().transitions_queued < 4ull * batch->count) s.Enqueue(batch);
    s.Pump();
  }
  const bool drained = s.Drain(Clock::now() + std::chrono::seconds(20));
  const dds::SenderCounters& c = s.counters();
  const PublisherReport report{f.actor_id,       c.transitions_sent,    c.batches_sent,
                               c.write_timeouts, c.transitions_dropped, drained};
  std::cout << nlohmann::json(report).dump() << std::endl;
  return drained ? 0 : 1;
}

// Cyclone's own ddsperf, pub -> sub, same sample size, on the configuration our processes
// use (the built-in loopback one unless CYCLONEDDS_URI is set): the median of its
// per-second rates, in MB/s (-1 when ddsperf is not installed).
double MeasureDdsperf(uint32_t sample_bytes, double seconds) {
  if (access("/usr/bin/ddsperf", X_OK) != 0) return -1;
  std::vector<std::string> env;
  const char* uri = std::getenv("CYCLONEDDS_URI");
  // Never let ddsperf fall back to Cyclone's default (multicast on every interface).
  if (uri == nullptr || *uri == '\0') {
    env.push_back(std::string("CYCLONEDDS_URI=") + dds::LoopbackConfig());
  }
  const std::string dur = std::to_string(static_cast<int>(std::max(3.0, seconds)) + 1);
  auto sub = Subprocess::Spawn({"/usr/bin/ddsperf", "-D", dur, "sub"}, true, env);
  if (!sub.ok()) return -1;
  auto pub = Subprocess::Spawn(
      {"/usr/bin/ddsperf", "-D", dur, "pub", "size", std::to_string(sample_bytes)}, true, env);
  if (!pub.ok()) return -1;
  std::istringstream lines(sub.value().ReadAll());
  pub.value().ReadAll();
  sub.value().Wait();
  pub.value().Wait();
  std::vector<double> rates;
  for (std::string line; std::getline(lines, line);) {
    const size_t at = line.find(" rate ");
    const size_t mb = line.find(" Mb/s");
    if (at == std::string::npos || mb == std::string::npos) continue;
    const size_t ks = line.find("kS/s ", at);
    if (ks == std::string::npos) continue;
    rates.push_back(std::atof(line.c_str() + ks + 5) / 8.0);  // Mb/s -> MB/s
  }
  if (rates.size() < 2) return -1;
  rates.erase(rates.begin());  // the first second includes discovery
  std::sort(rates.begin(), rates.end());
  return rates[rates.size() / 2];
}

int RunTransport(const TransportFlags& f) {
  Result<sim::ScenarioConfig> cfg = sim::LoadScenario(f.config);
  if (!cfg.ok()) {
    return log::Fail(cfg.status());
  }
  const EnvSpec shape = sim::MakeEnvSpec(cfg.value());
  const uint32_t per_batch = dds::TransitionsPerBatch(shape, f.batch_bytes, f.envs);
  const double sample_bytes =
      static_cast<double>(PrebuiltBatch(shape, per_batch, f.envs, 0).bytes());
  // ddsperf runs before and after ours and the reference is their mean: its own rate drifts
  // by 20 % between runs on these shared cores, and one run beside ours was a coin toss.
  const auto ddsperf_run = [&] {
    return f.ddsperf ? MeasureDdsperf(static_cast<uint32_t>(sample_bytes), 4) : -1;
  };
  const double ddsperf_before = ddsperf_run();
  const uint32_t domain_id = f.domain >= 0 ? f.domain : 1 + getpid() % 200;
  const std::string run = "bench-transport-" + std::to_string(getpid());
  auto domain = OpenDomain(domain_id, f.security_dir, "learner");
  if (!domain.ok()) {
    return log::Fail(domain.status());
  }
  std::mutex mu;
  PerSecondRate arrivals;
  auto ingest = dds::TransitionIngest::Start(domain.value(), run, shape,
                                             [&](const flotilla_msg_TransitionBatch& b) {
                                               std::lock_guard<std::mutex> lock(mu);
                                               arrivals.Add(Clock::now(), b.count);
                                             });
  if (!ingest.ok()) {
    return log::Fail(ingest.status());
  }
  const std::string self = SelfExecutable();
  std::vector<Subprocess> publishers;
  for (int a = 0; a < f.actors; ++a) {
    std::vector<std::string> argv = {self,
                                     "bench",
                                     "transport-publisher",
                                     "--config",
                                     f.config,
                                     "--run",
                                     run,
                                     "--domain",
                                     std::to_string(domain_id),
                                     "--actor-id",
                                     std::to_string(a),
                                     "--batch-bytes",
                                     std::to_string(f.batch_bytes),
                                     "--seconds",
                                     std::to_string(f.seconds)};
    if (!f.security_dir.empty()) {
      argv.push_back("--security-dir");
      argv.push_back(f.security_dir);
    }
    auto p = Subprocess::Spawn(argv, true);
    if (!p.ok()) {
      return log::Fail(p.status());
    }
    publishers.push_back(std::move(p).value());
  }
  uint64_t sent = 0;
  int failed = 0;
  for (Subprocess& p : publishers) {
    const std::string out = p.ReadAll();
    if (p.Wait() != 0) ++failed;
    const nlohmann::json j = nlohmann::json::parse(out, nullptr, /*allow_exceptions=*/false);
    if (j.is_object()) {
      sent += j.get<PublisherReport>().transitions_sent;
    } else {
      ++failed;
      log::Error("a transport publisher printed no report: {}", out.substr(0, 200));
    }
  }
  ingest.value()->WaitUntil([&](const dds::IngestCounters& c) { return c.transitions >= sent; },
                            std::chrono::seconds(10));
  const dds::IngestCounters c = ingest.value()->counters();
  double window, whole_rate;
  size_t steady_seconds;
  std::optional<double> steady_rate;
  {
    std::lock_guard<std::mutex> lock(mu);
    window = arrivals.window_seconds();
    whole_rate = arrivals.WholeWindowPerSecond();
    steady_rate = arrivals.SteadyPerSecond();
    steady_seconds = arrivals.steady_seconds();
  }
  // Measured as ddsperf measures the reference: the median second after the first. Runs too
  // short for one such second fall back to the whole window.
  const double rate = steady_rate.value_or(whole_rate);
  const double transition_bytes = sample_bytes / per_batch;
  const double mbps = rate * transition_bytes / 1e6;
  const int64_t lost = static_cast<int64_t>(sent) - static_cast<int64_t>(c.transitions) +
                       static_cast<int64_t>(c.total_rejected());
  const double ddsperf_after = ddsperf_run();
  const double ddsperf =
      ddsperf_before > 0 && ddsperf_after > 0 ? (ddsperf_before + ddsperf_after) / 2 : -1;
  if (f.json) {
    const nlohmann::ordered_json j = {{"bench", "transport"},
                                      {"scenario", cfg.value().name},
                                      {"actors", f.actors},
                                      {"secured", !f.security_dir.empty()},
                                      {"seconds", window},
                                      {"transitions_per_batch", per_batch},
                                      {"transition_bytes", transition_bytes},
                                      {"sample_bytes", sample_bytes},
                                      {"transitions_sent", sent},
                                      {"transitions_received", c.transitions},
                                      {"transitions_per_s", rate},
                                      {"megabytes_per_s", mbps},
                                      {"steady_seconds", steady_seconds},
                                      {"whole_window_transitions_per_s", whole_rate},
                                      {"lost", lost},
                                      {"gaps", c.gaps},
                                      {"rejected", c.total_rejected()},
                                      {"ddsperf_megabytes_per_s", ddsperf},
                                      {"ddsperf_before_megabytes_per_s", ddsperf_before},
                                      {"ddsperf_after_megabytes_per_s", ddsperf_after}};
    std::cout << j.dump() << "\n";
  } else {
    std::printf("%s: %d publishers -> 1 ingest%s, %u transitions per %.0f-byte sample, %.1f s\n",
                cfg.value().name.c_str(), f.actors, f.security_dir.empty() ? "" : " (DDS Security)",
                per_batch, sample_bytes, window);
    std::printf(
        "  %.0f transitions/s, %.1f MB/s (median of %zu s after the first; %.0f transitions/s "
        "over the whole window), lost %lld, gaps %llu, rejected %llu\n",
        rate, mbps, steady_seconds, whole_rate, static_cast<long long>(lost),
        static_cast<unsigned long long>(c.gaps),
        static_cast<unsigned long long>(c.total_rejected()));
    if (ddsperf > 0) {
      std::printf(
          "  ddsperf, same sample size and configuration: %.1f MB/s, the mean of %.1f before and "
          "%.1f after (ours %.0f%%)\n",
          ddsperf, ddsperf_before, ddsperf_after, 100.0 * mbps / ddsperf);
    }
  }
  return failed == 0 && lost == 0 ? 0 : 1;
}

}  // namespace

void AddBenchTransportCommand(CLI::App& bench, int* exit_code) {
  const ActorSettings defaults = DefaultExperiment().actor;
  auto f = std::make_shared<TransportFlags>();
  f->batch_bytes = defaults.batch_bytes;
  f->envs = static_cast<uint32_t>(defaults.envs);
  CLI::App* cmd = bench.add_subcommand(
      "transport", "N publisher processes (the actor's sender) streaming to one ingest");
  cmd->add_option("--config", f->config, "scenario .textproto (sets K and obs size)")->required();
  cmd->add_option("--actors", f->actors, "publisher processes")
      ->capture_default_str()
      ->check(CLI::Range(1, 32));
  cmd->add_option("--seconds", f->seconds, "sending time per publisher")
      ->capture_default_str()
      ->check(CLI::Range(0.5, 600.0));
  cmd->add_option("--batch-bytes", f->batch_bytes, "payload per sample")
      ->capture_default_str()
      ->check(CLI::Range(1024, 16 << 20));
  cmd->add_option("--domain", f->domain, "DDS domain (default: derived from the pid)")
      ->check(CLI::Range(0, 200));
  cmd->add_flag("--json", f->json, "print one JSON object");
  cmd->add_flag("!--no-ddsperf", f->ddsperf, "skip the ddsperf reference run");
  cmd->add_option("--security-dir", f->security_dir,
                  "DDS Security on (deploy/security/make-certs.sh DIR): the ingest as the "
                  "learner, the publishers as actors; ddsperf stays plain");
  cmd->callback([f, exit_code] { *exit_code = RunTransport(*f); });

  auto p = std::make_shared<PublisherFlags>();
  p->batch_bytes = f->batch_bytes;
  p->envs = f->envs;
  CLI::App* pub = bench.add_subcommand("transport-publisher", "");  // spawned by `transport`
  pub->group("");
  pub->add_option("--config", p->config)->required();
  pub->add_option("--run", p->run)->required();
  pub->add_option("--domain", p->domain)->required();
  pub->add_option("--actor-id", p->actor_id)->required();
  pub->add_option("--batch-bytes", p->batch_bytes);
  pub->add_option("--seconds", p->seconds);
  pub->add_option("--security-dir", p->security_dir);
  pub->callback([p, exit_code] { *exit_code = RunPublisher(*p); });
}

}  // namespace flotilla::tools
