// `flotilla top`: a live table of the learner and every actor heard on the status topics.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <thread>

#include "common/dds/actor_status.h"
#include "common/dds/learner_status.h"
#include "common/log.h"
#include "common/stop_signal.h"
#include "tools/cli/commands.h"
#include "tools/cli/fleet_view.h"
#include "tools/process/process_setup.h"

namespace flotilla::tools {
namespace {

struct TopFlags {
  std::string run = "*";
  uint32_t domain = 0;
  bool once = false;
  bool json = false;
  double interval_s = 1.0;
  double listen_s = 2.5;
  double gone_after_s = 3.0;
  std::string security_dir;
};

int RunTop(const TopFlags& f) {
  StopSignal stop;
  auto domain = OpenDomain(f.domain, f.security_dir, "monitor");
  if (!domain.ok()) return log::Fail(domain.status());
  auto actors = dds::ActorStatusReader::Open(domain.value(), f.run);
  if (!actors.ok()) return log::Fail(actors.status());
  auto learners = dds::LearnerStatusFeed::Open(domain.value(), f.run);
  if (!learners.ok()) return log::Fail(learners.status());
  using Clock = FleetView::Clock;
  FleetView view(
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(f.gone_after_s)));
  auto poll = [&] {
    const auto now = Clock::now();
    actors.value()->TakeAll([&](const flotilla_msg_ActorStatus& s) { view.Observe(s, now); });
    learners.value()->TakeAll([&](const flotilla_msg_LearnerStatus& s) { view.Observe(s, now); });
  };
  const auto start = Clock::now();
  auto next_draw = start;
  const auto interval =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(f.interval_s));
  while (!stop.stopped()) {
    poll();
    const auto now = Clock::now();
    if (f.once) {
      // Every process publishes its status about once a second: listen a little longer.
      if (now - start < std::chrono::duration<double>(f.listen_s)) {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        continue;
      }
      if (f.json) {
        for (const std::string& line : view.JsonLines(now)) std::cout << line << "\n";
      } else {
        std::cout << view.Table(now);
      }
      std::cout << std::flush;
      return kExitOk;
    }
    if (now >= next_draw) {
      if (f.json) {
        for (const std::string& line : view.JsonLines(now)) std::cout << line << "\n";
      } else {
        // Home and clear, then the table: a `top`-like screen without curses.
        std::cout << "\033[H\033[2J"
                  << "flotilla top: run " << f.run << ", DDS domain " << f.domain << " (every "
                  << f.interval_s << " s; Ctrl-C quits)\n\n"
                  << view.Table(now);
      }
      std::cout << std::flush;
      next_draw = now + interval;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return kExitOk;
}

}  // namespace

void AddTopCommand(CLI::App& app, int* exit_code) {
  auto f = std::make_shared<TopFlags>();
  CLI::App* c = app.add_subcommand(
      "top",
      "live table of a run's learner and actors, across hosts, from their status topics "
      "(uses CYCLONEDDS_URI like the processes; loopback without it)");
  c->add_option("--run", f->run, "run name, or a pattern (\"*\": every run on the domain)")
      ->capture_default_str();
  c->add_option("--domain", f->domain, "DDS domain (flotilla train prints the one it uses)")
      ->capture_default_str()
      ->check(CLI::Range(0, 200));
  c->add_option("--security-dir", f->security_dir,
                "DDS Security material (deploy/security/make-certs.sh DIR): listens as the "
                "monitor identity");
  c->add_flag("--once", f->once, "print one snapshot and exit (after listening --listen s)");
  c->add_flag("--json", f->json, "one JSON object per process and a totals object per snapshot");
  c->add_option("--interval", f->interval_s, "seconds between screens")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  c->add_option("--listen", f->listen_s, "with --once: seconds to listen before printing")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  c->add_option("--gone-after", f->gone_after_s,
                "a process not heard from for this many seconds is shown gone")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  c->callback([f, exit_code] { *exit_code = RunTop(*f); });
}

}  // namespace flotilla::tools
