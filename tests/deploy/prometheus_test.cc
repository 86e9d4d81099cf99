// Debian's Prometheus server scrapes a running learner and actor (--metrics-port); the
// values it serves agree with the processes' own status. Everything runs in a network
// namespace of the test's own, so the ports are private to it.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "tests/support/dds_test_support.h"
#include "tests/support/json_support.h"
#include "tools/netns/netns_hosts.h"

namespace flotilla {
namespace {

using Clock = std::chrono::steady_clock;
using json = nlohmann::json;

class PrometheusTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string why = tools::NetnsHosts::Unavailable();
    if (!why.empty()) GTEST_SKIP() << why;
    if (!std::filesystem::exists("/usr/bin/prometheus")) {
      GTEST_SKIP() << "needs Debian's prometheus package (deploy/run.sh setup installs it)";
    }
    auto c = tools::NetnsHosts::Create(1, dir_.path());
    ASSERT_TRUE(c.ok()) << c.status().message();
    cluster_ = std::move(c).value();
  }

  // The value of `expr` (one series) that the server answers now, if any.
  std::optional<double> Query(const std::string& expr) {
    auto p = cluster_->Spawn(
        1, {"/usr/bin/promtool", "query", "instant", "-o", "json", "http://127.0.0.1:9090", expr},
        true);
    if (!p.ok()) return std::nullopt;
    const std::string out = p.value().ReadAll();
    if (p.value().Wait() != 0) return std::nullopt;
    const json j = json::parse(out, nullptr, /*allow_exceptions=*/false);
    if (!j.is_array() || j.size() != 1) return std::nullopt;
    return std::stod(j[0]["value"][1].get<std::string>());
  }
  // Queries until pred holds or 40 s pass. Between queries it waits for the learner's next
  // status line (one a second, like the 1 s scrape), so each query can see a new scrape.
  std::optional<double> QueryUntil(const std::string& expr, const std::function<bool(double)>& pred,
                                   Subprocess& learner) {
    const auto deadline = Clock::now() + std::chrono::seconds(40);
    std::optional<double> v;
    while (Clock::now() < deadline) {
      v = Query(expr);
      if (v && pred(*v)) return v;
      learner.ReadLine(std::chrono::milliseconds(1000));
    }
    return v;
  }

  testing::TempDir dir_;
  std::unique_ptr<tools::NetnsHosts> cluster_;
};

TEST_F(PrometheusTest, TheServerScrapesTheLearnerAndActorAndAgreesWithTheirStatus) {
  const std::string exp = testing::WriteExperiment(
      dir_, "paper_2usv.textproto",
      "envs: 8 max_env_steps_per_s: 2000 exploration { warmup_steps: 500 }");
  const std::string run = testing::UniqueRun("prom");
  auto learner = cluster_->Spawn(
      1,
      {std::string(FLOTILLA_BINARY_DIR) + "/bin/flotilla-learner", "--config", exp, "--run", run,
       "--run-dir", dir_.path() + "/run", "--json", "--metrics-port", "9464"},
      true);
  ASSERT_TRUE(learner.ok());
  auto actor = cluster_->Spawn(1,
                               {testing::ActorBinary(), "--config", exp, "--run", run, "--actor-id",
                                "1", "--json", "--metrics-port", "9465"},
                               true);
  ASSERT_TRUE(actor.ok());
  const std::string config = dir_.path() + "/prometheus.yml";
  std::ofstream(config) << "global:\n  scrape_interval: 1s\n"
                        << "scrape_configs:\n  - job_name: flotilla\n    static_configs:\n"
                        << "      - targets: ['127.0.0.1:9464', '127.0.0.1:9465']\n";
  auto server = cluster_->Spawn(1,
                                {"/usr/bin/prometheus", "--config.file=" + config,
                                 "--storage.tsdb.path=" + dir_.path() + "/tsdb",
                                 "--web.listen-address=127.0.0.1:9090", "--log.level=warn"},
                                false);
  ASSERT_TRUE(server.ok());

  // While the actor runs: its env-step counter reaches the server.
  const auto steps = QueryUntil(
      "flotilla_actor_env_steps_total", [](double v) { return v > 0; }, learner.value());
  ASSERT_TRUE(steps && *steps > 0) << "the server never had the actor's env steps";
  const auto updates = QueryUntil(
      "flotilla_learner_updates_total", [](double v) { return v > 0; }, learner.value());
  ASSERT_TRUE(updates && *updates > 0) << "the server never had the learner's updates";

  // Once the actor has stopped, the learner's total no longer moves: the server's value
  // must equal what the actor sent and what the learner says it received.
  actor.value().Signal(SIGTERM);
  const std::string out = actor.value().ReadAll();
  ASSERT_EQ(actor.value().Wait(), 0);
  const double sent = testing::JsonField(out.substr(out.rfind('{')), "transitions_sent");
  ASSERT_GT(sent, 0);
  EXPECT_LE(*steps, testing::JsonField(out.substr(out.rfind('{')), "env_steps"));
  const auto received = QueryUntil(
      "flotilla_transitions_received_total", [&](double v) { return v == sent; }, learner.value());
  EXPECT_TRUE(received && *received == sent)
      << "server: " << (received ? *received : -1) << ", actor sent " << sent;
  // The ingest latency histogram counted every accepted batch.
  const auto batches = QueryUntil(
      "flotilla_ingest_batch_latency_seconds_count", [](double v) { return v > 0; },
      learner.value());
  EXPECT_TRUE(batches && *batches > 0) << "no ingest latency histogram on the server";
  double learner_says = -1;
  for (int i = 0; i < 50 && learner_says != sent; ++i) {
    auto l = learner.value().ReadLine(std::chrono::milliseconds(200));
    if (l) learner_says = testing::JsonField(*l, "transitions");
  }
  EXPECT_EQ(learner_says, sent);
  server.value().Signal(SIGTERM);
  server.value().Wait();
  learner.value().Signal(SIGTERM);
  learner.value().ReadAll();
  EXPECT_EQ(learner.value().Wait(), 0);
}

}  // namespace
}  // namespace flotilla
