#include "learner/progress.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include "tests/support/dds_test_support.h"

namespace flotilla::learner {
namespace {

ProgressRecord Sample() {
  ProgressRecord r;
  r.event = "eval";
  r.wall_s = 12.5;
  r.updates = 4000;
  r.policy_version = 3990;
  r.transitions = 123456;
  r.transitions_per_s = 3000.5;
  r.updates_per_s = 180.25;
  r.transitions_per_s_avg = 2900.5;
  r.updates_per_s_avg = 170.5;
  r.env_steps_per_s = 3100;
  r.env_steps_per_s_avg = 2950;
  r.actor_throttled_share = 0.375;
  r.replay_size = 100000;
  r.actors_alive = 2;
  r.slow_down = true;
  r.gaps = 1;
  r.rejected = 2;
  r.lag_mean = 3.5;
  r.lag_max = 9;
  r.critic_loss = 0.125;
  r.actor_loss = -1.5;
  r.actor_success_rate = 0.75;
  r.eval_success_rate = 0.5;
  r.eval_usv_collision_rate = 0.25;
  r.eval_mean_return = 10;
  r.incarnation = 0xfedcba9876543210ULL;
  r.actors_gone = 1;
  r.actors = {{1, 5000, 50, 50, 0, true}, {7, 300, 3, 4, 1, false}};
  r.ingest_latency.Observe(0.003);
  r.ingest_latency.Observe(0.003);
  r.ingest_latency.Observe(2.0);
  return r;
}

TEST(ProgressTest, TheJsonFormReadsBackAsTheSameRecord) {
  const ProgressRecord a = Sample();
  const std::string line = a.ToJson();
  EXPECT_EQ(line.rfind("{\"event\":\"eval\"", 0), 0u) << "the event comes first: " << line;
  EXPECT_EQ(line.find('\n'), std::string::npos);
  Result<ProgressRecord> b = ProgressRecord::FromJson(line);
  ASSERT_TRUE(b.ok()) << b.status().message();
  EXPECT_EQ(b.value().event, a.event);
  EXPECT_EQ(b.value().updates, a.updates);
  EXPECT_EQ(b.value().policy_version, a.policy_version);
  EXPECT_EQ(b.value().transitions, a.transitions);
  EXPECT_EQ(b.value().slow_down, a.slow_down);
  EXPECT_EQ(b.value().lag_max, a.lag_max);
  EXPECT_DOUBLE_EQ(b.value().updates_per_s, a.updates_per_s);
  EXPECT_DOUBLE_EQ(b.value().transitions_per_s_avg, a.transitions_per_s_avg);
  EXPECT_DOUBLE_EQ(b.value().updates_per_s_avg, a.updates_per_s_avg);
  EXPECT_DOUBLE_EQ(b.value().env_steps_per_s, a.env_steps_per_s);
  EXPECT_DOUBLE_EQ(b.value().env_steps_per_s_avg, a.env_steps_per_s_avg);
  EXPECT_EQ(b.value().actor_throttled_share, a.actor_throttled_share);
  EXPECT_EQ(b.value().actor_success_rate, a.actor_success_rate);
  EXPECT_FALSE(b.value().actor_mean_return.has_value()) << "absent stays absent";
  EXPECT_EQ(b.value().eval_usv_collision_rate, a.eval_usv_collision_rate);
  EXPECT_EQ(b.value().incarnation, a.incarnation);
  EXPECT_EQ(b.value().actors_gone, 1);
  ASSERT_EQ(b.value().actors.size(), 2u);
  EXPECT_EQ(b.value().actors[1].actor_id, 7u);
  EXPECT_EQ(b.value().actors[1].next_sequence, 4u);
  EXPECT_EQ(b.value().actors[1].gaps, 1u);
  EXPECT_FALSE(b.value().actors[1].alive);
  EXPECT_EQ(b.value().actors[0].transitions, 5000u);
  EXPECT_EQ(b.value().ingest_latency.counts, a.ingest_latency.counts);
  EXPECT_EQ(b.value().ingest_latency.total, 3u);
  EXPECT_DOUBLE_EQ(b.value().ingest_latency.sum_s, a.ingest_latency.sum_s);
}

TEST(ProgressTest, ARanksRecordsCarryItsPlaceAndTheGroupRecordItsStore) {
  ProgressRecord alone = Sample();
  EXPECT_EQ(alone.ToJson().find("\"rank\""), std::string::npos) << "one learner: no rank";
  ProgressRecord ranked = Sample();
  ranked.rank = 1;
  ranked.world_size = 2;
  Result<ProgressRecord> back = ProgressRecord::FromJson(ranked.ToJson());
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(back.value().rank, 1);
  EXPECT_EQ(back.value().world_size, 2);
  ProgressRecord group;
  group.event = "group";
  group.world_size = 2;
  group.group_store_port = 40123;
  Result<ProgressRecord> g = ProgressRecord::FromJson(group.ToJson());
  ASSERT_TRUE(g.ok()) << g.status().message();
  EXPECT_EQ(g.value().group_store_port, 40123);
  EXPECT_EQ(g.value().rank, 0);
  std::ostringstream console;
  ConsoleLogger(console).Write(group);
  EXPECT_NE(console.str().find("--group-store HOST:40123"), std::string::npos) << console.str();
}

TEST(ProgressTest, NonFiniteLossesAreWrittenAsNullAndGarbageIsRefused) {
  ProgressRecord r = Sample();
  r.critic_loss = std::nan("");
  const std::string line = r.ToJson();
  EXPECT_NE(line.find("\"critic_loss\":null"), std::string::npos) << line;
  EXPECT_TRUE(ProgressRecord::FromJson(line).ok());
  EXPECT_FALSE(ProgressRecord::FromJson("updates 12 (not json)").ok());
  EXPECT_FALSE(ProgressRecord::FromJson("{\"updates\":\"many\",\"event\":\"x\"}").ok());
}

TEST(ProgressTest, CsvRowsHaveTheHeadersColumnsAndEmptyCellsForMissingFigures) {
  testing::TempDir dir;
  const std::string path = dir.path() + "/metrics.csv";
  {
    auto csv = CsvLogger::Open(path, /*append=*/false);
    ASSERT_TRUE(csv.ok()) << csv.status().message();
    csv.value()->Write(Sample());
    ProgressRecord early;
    early.event = "metrics";
    csv.value()->Write(early);
  }
  {
    auto again = CsvLogger::Open(path, /*append=*/true);  // a resumed run: no second header
    ASSERT_TRUE(again.ok());
    again.value()->Write(Sample());
  }
  std::ifstream in(path);
  std::string header, row, early, resumed;
  std::getline(in, header);
  std::getline(in, row);
  std::getline(in, early);
  std::getline(in, resumed);
  EXPECT_EQ(header, CsvLogger::Header());
  auto columns = [](const std::string& s) { return std::count(s.begin(), s.end(), ',') + 1; };
  EXPECT_EQ(columns(row), columns(header));
  EXPECT_EQ(columns(early), columns(header));
  EXPECT_EQ(row, resumed);
  EXPECT_NE(early.find(",,,,,"), std::string::npos)
      << "no actor or evaluation figures yet: " << early;
  EXPECT_FALSE(CsvLogger::Open("/no/such/dir/metrics.csv", false).ok());
}

}  // namespace
}  // namespace flotilla::learner
