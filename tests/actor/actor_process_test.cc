// Real flotilla-actor processes on the loopback DDS configuration, a unique domain and run.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <map>
#include <memory>
#include <mutex>

#include "common/dds/topics.h"
#include "common/dds/transition_ingest.h"
#include "common/dds/weights_publisher.h"
#include "common/subprocess.h"
#include "policy/random_policy.h"
#include "tests/support/dds_test_support.h"
#include "tests/support/json_support.h"

namespace flotilla {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;
using std::chrono::seconds;

// paper_2usv: K = 2, LOCAL observation 6 + 2 + 5 = 13 floats, 2 actions.
const EnvSpec kShape{2, 13, 2};

class ActorProcessTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto d = dds::Domain::Open(testing::TestDomain());
    ASSERT_TRUE(d.ok()) << d.status().message();
    domain_ = std::make_unique<dds::Domain>(std::move(d).value());
  }
  void StartIngest() {
    auto in = dds::TransitionIngest::Start(*domain_, run_, kShape,
                                           [this](const flotilla_msg_TransitionBatch& b) {
                                             std::lock_guard<std::mutex> lock(mu_);
                                             versions_[b.policy_version] += b.count;
                                           });
    ASSERT_TRUE(in.ok()) << in.status().message();
    ingest_ = std::move(in).value();
  }
  Subprocess StartActor(const std::string& experiment, int id, int64_t max_steps) {
    auto p = Subprocess::Spawn(
        {testing::ActorBinary(), "--config", experiment, "--run", run_, "--actor-id",
         std::to_string(id), "--domain", std::to_string(testing::TestDomain()), "--max-steps",
         std::to_string(max_steps), "--json"},
        /*capture_stdout=*/true);
    EXPECT_TRUE(p.ok()) << p.status().message();
    return std::move(p).value();
  }
  // The last JSON status line an actor printed before exiting.
  static std::string LastLine(Subprocess& p) {
    const std::string out = p.ReadAll();
    const size_t end = out.find_last_not_of('\n');
    if (end == std::string::npos) return "";
    const size_t start = out.rfind('\n', end);
    return out.substr(start == std::string::npos ? 0 : start + 1, end + 1);
  }
  // Reads the actor's status lines until one satisfies pred (15 s at most).
  static bool WaitForStatus(Subprocess& actor,
                            const std::function<bool(const std::string&)>& pred) {
    const auto deadline = Clock::now() + seconds(15);
    while (Clock::now() < deadline) {
      if (auto line = actor.ReadLine(milliseconds(500)); line && pred(*line)) return true;
    }
    return false;
  }
  // Actors that act at random, forever, at a modest rate: a steady stream; `status` adds
  // settings such as a shorter status period.
  std::string StreamingExperiment(const std::string& status = "") const {
    return testing::WriteExperiment(dir_, "paper_2usv.textproto",
                                    "envs: 16 max_env_steps_per_s: 4000 " + status +
                                        " exploration { warmup_steps: 100000000 }");
  }
  // Actors that act on received weights at once, reporting five times a second.
  std::string ActingExperiment() const {
    return testing::WriteExperiment(
        dir_, "paper_2usv.textproto",
        "envs: 16 max_env_steps_per_s: 4000 status_period_s: 0.2 exploration { warmup_steps: 0 }");
  }
  static long long Field(const std::string& line, const std::string& key) {
    return static_cast<long long>(testing::JsonField(line, key));
  }

  const std::string run_ =
      testing::UniqueRun(::testing::UnitTest::GetInstance()->current_test_info()->name());
  testing::TempDir dir_;
  std::unique_ptr<dds::Domain> domain_;
  std::mutex mu_;
  std::map<uint64_t, uint64_t> versions_;  // policy version -> transitions received
  // Last, so it goes first: its thread writes versions_ until it is destroyed.
  std::unique_ptr<dds::TransitionIngest> ingest_;
};

TEST_F(ActorProcessTest, TwoActorsDeliverEveryBatchIntactAndInOrder) {
  StartIngest();
  const std::string exp = testing::WriteExperiment(
      dir_, "paper_2usv.textproto", "envs: 16 exploration { warmup_steps: 1000000 }");
  Subprocess a = StartActor(exp, 1, 4000);
  Subprocess b = StartActor(exp, 2, 4000);
  EXPECT_EQ(a.Wait(), 0);
  EXPECT_EQ(b.Wait(), 0);
  ASSERT_TRUE(ingest_->WaitUntil([](const dds::IngestCounters& c) { return c.transitions >= 8000; },
                                 seconds(10)));
  const dds::IngestCounters c = ingest_->counters();
  EXPECT_EQ(c.transitions, 8000u);
  EXPECT_EQ(c.gaps, 0u);
  EXPECT_EQ(c.out_of_order, 0u);
  EXPECT_EQ(c.total_rejected(), 0u);  // every checksum matched
  const std::vector<dds::ActorRecord> actors = ingest_->actors();
  ASSERT_EQ(actors.size(), 2u);
  for (const dds::ActorRecord& r : actors) {
    EXPECT_EQ(r.transitions, 4000u) << "actor " << r.actor_id;
    EXPECT_EQ(r.next_sequence, r.batches) << "actor " << r.actor_id;
  }
}

TEST_F(ActorProcessTest, ALateJoiningActorReceivesTheCurrentWeights) {
  StartIngest();
  auto weights = dds::WeightsPublisher::Create(*domain_, run_, 1);
  ASSERT_TRUE(weights.ok()) << weights.status().message();
  const PolicyParams p = policy::RandomPolicy({{2, 13, 2}, {16, 16}}, 3);
  ASSERT_TRUE(weights.value()->Publish(p, 6).ok());
  ASSERT_TRUE(weights.value()->Publish(p, 7).ok());
  // No warm-up: the actor cannot step until it holds weights.
  const std::string exp = testing::WriteExperiment(dir_, "paper_2usv.textproto",
                                                   "envs: 16 exploration { warmup_steps: 0 }");
  Subprocess a = StartActor(exp, 1, 320);
  EXPECT_EQ(a.Wait(), 0);
  const std::string last = LastLine(a);
  EXPECT_EQ(Field(last, "policy_version"), 7) << last;
  ASSERT_TRUE(ingest_->WaitUntil([](const dds::IngestCounters& c) { return c.transitions >= 320; },
                                 seconds(10)));
  std::lock_guard<std::mutex> lock(mu_);
  EXPECT_EQ(versions_[7], 320u);
}

TEST_F(ActorProcessTest, BadWeightsAreRejectedAndTheActorKeepsItsPolicy) {
  StartIngest();
  auto weights = dds::WeightsPublisher::Create(*domain_, run_, 1);
  ASSERT_TRUE(weights.ok()) << weights.status().message();
  ASSERT_TRUE(weights.value()->Publish(policy::RandomPolicy({{2, 13, 2}, {16, 16}}, 3), 3).ok());
  const std::string exp = ActingExperiment();
  Subprocess a = StartActor(exp, 1, 0);
  ASSERT_TRUE(
      WaitForStatus(a, [](const std::string& l) { return Field(l, "policy_version") == 3; }));
  // Wrong hidden sizes for this run, then a non-finite parameter.
  ASSERT_TRUE(weights.value()->Publish(policy::RandomPolicy({{2, 13, 2}, {16, 8}}, 4), 4).ok());
  // KEEP_LAST 1 may coalesce back-to-back versions: let the first bad one land.
  ASSERT_TRUE(
      WaitForStatus(a, [](const std::string& l) { return Field(l, "weights_rejected") == 1; }));
  PolicyParams nan = policy::RandomPolicy({{2, 13, 2}, {16, 16}}, 5);
  nan.agents[0][1].bias[2] = std::nanf("");
  ASSERT_TRUE(weights.value()->Publish(nan, 5).ok());
  EXPECT_TRUE(WaitForStatus(a, [](const std::string& l) {
    return Field(l, "weights_rejected") == 2 && Field(l, "policy_version") == 3;
  }));
  a.Signal(SIGTERM);
  EXPECT_EQ(a.Wait(), 0);
}

TEST_F(ActorProcessTest, AnActorEndsUpOnTheNewestOfManyQuickVersions) {
  auto weights = dds::WeightsPublisher::Create(*domain_, run_, 1);
  ASSERT_TRUE(weights.ok()) << weights.status().message();
  const PolicyParams p = policy::RandomPolicy({{2, 13, 2}, {16, 16}}, 3);
  ASSERT_TRUE(weights.value()->Publish(p, 1).ok());
  const std::string exp = ActingExperiment();
  Subprocess a = StartActor(exp, 1, 0);
  ASSERT_TRUE(
      WaitForStatus(a, [](const std::string& l) { return Field(l, "policy_version") == 1; }));
  for (uint64_t v = 2; v <= 30; ++v) ASSERT_TRUE(weights.value()->Publish(p, v).ok());
  EXPECT_TRUE(
      WaitForStatus(a, [](const std::string& l) { return Field(l, "policy_version") == 30; }));
  a.Signal(SIGTERM);
  EXPECT_EQ(a.Wait(), 0);
}

TEST_F(ActorProcessTest, AnActorSurvivesTheLearnerGoingAwayAndStreamsToTheNextOne) {
  StartIngest();
  const std::string exp = StreamingExperiment();
  Subprocess a = StartActor(exp, 1, 0);
  ASSERT_TRUE(ingest_->WaitUntil([](const dds::IngestCounters& c) { return c.transitions >= 1000; },
                                 seconds(15)));
  ingest_.reset();  // the learner goes away
  StartIngest();    // and a new one comes up
  ASSERT_TRUE(ingest_->WaitUntil([](const dds::IngestCounters& c) { return c.transitions >= 2000; },
                                 seconds(15)));
  EXPECT_EQ(ingest_->counters().total_rejected(), 0u);
  // The only gaps are the batches the actor still holds from before the switch (nothing
  // here acknowledges them; a learner's status would have them written again): all numbered
  // below the first batch the new ingest got, none after it.
  ASSERT_EQ(ingest_->actors().size(), 1u);
  const dds::ActorRecord r = ingest_->actors()[0];
  EXPECT_EQ(r.gaps, r.missing.size());
  for (uint64_t m : r.missing) EXPECT_LT(m, r.next_sequence - r.batches);
  a.Signal(SIGTERM);
  EXPECT_EQ(a.Wait(), 0);
}

TEST_F(ActorProcessTest, AKilledActorIsSeenGoneWithinThreeSecondsAndOthersKeepStreaming) {
  StartIngest();
  const std::string exp = StreamingExperiment();
  Subprocess victim = StartActor(exp, 1, 0);
  Subprocess survivor = StartActor(exp, 2, 0);
  ASSERT_TRUE(ingest_->WaitUntil([](const dds::IngestCounters& c) { return c.actors_alive == 2; },
                                 seconds(15)));
  const auto killed_at = Clock::now();
  victim.Signal(SIGKILL);
  EXPECT_EQ(victim.Wait(), 128 + SIGKILL);
  ASSERT_TRUE(ingest_->WaitUntil([](const dds::IngestCounters& c) { return c.actors_gone == 1; },
                                 seconds(10)));
  const double seen_after = std::chrono::duration<double>(Clock::now() - killed_at).count();
  EXPECT_LE(seen_after, 3.0);
  for (const dds::ActorRecord& r : ingest_->actors()) EXPECT_EQ(r.alive, r.actor_id == 2);
  const uint64_t before = ingest_->counters().transitions;
  EXPECT_TRUE(ingest_->WaitUntil(
      [before](const dds::IngestCounters& c) { return c.transitions >= before + 2000; },
      seconds(10)));
  survivor.Signal(SIGTERM);  // a clean stop: flush, final status, exit 0
  EXPECT_EQ(survivor.Wait(), 0);
  EXPECT_NE(LastLine(survivor).find("\"stopping\":true"), std::string::npos);
  EXPECT_EQ(ingest_->counters().gaps, 0u);
}

TEST_F(ActorProcessTest, AnActorPausesWhileTheLearnerAsksToSlowDownAndResumesAfter) {
  StartIngest();
  auto writer = dds::OpenWriter(*domain_, run_, &flotilla_msg_LearnerStatus_desc,
                                dds::kLearnerStatusTopic, dds::StatusQos());
  ASSERT_TRUE(writer.ok()) << writer.status().message();
  const std::string exp = StreamingExperiment("status_period_s: 0.2");
  Subprocess a = StartActor(exp, 1, 0);
  ASSERT_TRUE(WaitForStatus(a, [](const std::string& l) { return Field(l, "env_steps") > 0; }));
  // The learner's status is best-effort: it says it again and again, as the learner does.
  auto say = [&](bool slow_down) {
    flotilla_msg_LearnerStatus st{};
    st.run = const_cast<char*>(run_.c_str());
    st.slow_down = slow_down;
    ASSERT_TRUE(dds::WriteNow(writer.value(), &st, "LearnerStatus").ok());
  };
  long long paused_at = -1;
  auto paused = [&](const std::string& l) {
    if (l.find("\"throttled\":true") == std::string::npos) {
      say(true);
      return false;
    }
    // Two consecutive paused statuses with the same step count: it really stopped.
    const bool same = Field(l, "env_steps") == paused_at;
    paused_at = Field(l, "env_steps");
    say(true);
    return same;
  };
  say(true);
  std::string paused_line;
  ASSERT_TRUE(WaitForStatus(a, [&](const std::string& l) {
    paused_line = l;
    return paused(l);
  })) << "the actor did not pause";
  EXPECT_EQ(ingest_->counters().total_rejected(), 0u);
  // Paused, its status says how much of the time it was; its rate since the start stays.
  EXPECT_GT(testing::JsonField(paused_line, "throttled_share"), 0.0) << paused_line;
  EXPECT_LE(testing::JsonField(paused_line, "throttled_share"), 1.0) << paused_line;
  EXPECT_GT(testing::JsonField(paused_line, "throttled_share_avg"), 0.0) << paused_line;
  EXPECT_GT(testing::JsonField(paused_line, "env_steps_per_s_avg"), 0.0) << paused_line;
  auto resumed = [&](const std::string& l) {
    say(false);
    return l.find("\"throttled\":false") != std::string::npos &&
           Field(l, "env_steps") > paused_at + 100;
  };
  ASSERT_TRUE(WaitForStatus(a, resumed)) << "the actor did not resume";
  // A learner that asked and then went silent (died) does not hold the actor for ever.
  paused_at = -1;
  ASSERT_TRUE(WaitForStatus(a, paused)) << "the actor did not pause again";
  ASSERT_TRUE(WaitForStatus(a, [&](const std::string& l) {
    return l.find("\"throttled\":false") != std::string::npos &&
           Field(l, "env_steps") > paused_at + 100;
  })) << "the actor stayed paused after the learner went silent";
  a.Signal(SIGTERM);
  EXPECT_EQ(a.Wait(), 0);
}

TEST_F(ActorProcessTest, AnActorHoldsTheLearnersPaceOrItsOwnCapWhicheverIsSlower) {
  StartIngest();
  auto writer = dds::OpenWriter(*domain_, run_, &flotilla_msg_LearnerStatus_desc,
                                dds::kLearnerStatusTopic, dds::StatusQos());
  ASSERT_TRUE(writer.ok()) << writer.status().message();
  const std::string exp = StreamingExperiment("status_period_s: 0.2");  // capped at 4,000/s
  Subprocess a = StartActor(exp, 1, 0);
  double pace = 0;
  auto say = [&] {
    flotilla_msg_LearnerStatus st{};
    st.run = const_cast<char*>(run_.c_str());
    st.actor_pace = pace;
    ASSERT_TRUE(dds::WriteNow(writer.value(), &st, "LearnerStatus").ok());
  };
  // The env steps per second over 3 s of status lines once the actor reports `pace`, and
  // the last of those lines.
  auto measure = [&](std::string* last) {
    double t0 = -1, steps0 = 0, rate = -1;
    EXPECT_TRUE(WaitForStatus(
        a,
        [&](const std::string& l) {
          say();
          if (testing::JsonField(l, "learner_pace") != pace) return false;
          const double t = std::chrono::duration<double>(Clock::now().time_since_epoch()).count();
          const double steps = testing::JsonField(l, "env_steps");
          if (t0 < 0) {
            t0 = t;
            steps0 = steps;
            return false;
          }
          *last = l;
          rate = (steps - steps0) / (t - t0);
          return t - t0 >= 3;
        }))
        << "the actor did not report the pace " << pace;
    return rate;
  };
  std::string line;
  pace = 1000;  // below the cap: the learner's pace holds, and counts as held back
  const double paced = measure(&line);
  EXPECT_GT(paced, 700) << line;
  EXPECT_LT(paced, 1300) << line;
  EXPECT_GT(testing::JsonField(line, "throttled_share"), 0.3) << line;
  EXPECT_EQ(line.find("\"throttled\":true"), std::string::npos) << "paced, not paused: " << line;
  pace = 100000;  // above the cap: the cap holds
  const double capped = measure(&line);
  EXPECT_GT(capped, 2800) << line;
  EXPECT_LT(capped, 4600) << line;
  a.Signal(SIGTERM);
  EXPECT_EQ(a.Wait(), 0);
  EXPECT_EQ(ingest_->counters().total_rejected(), 0u);
}

TEST_F(ActorProcessTest, AnActorKeepsItsDataUntilALearnerAppears) {
  const std::string exp = StreamingExperiment("status_period_s: 0.2");
  Subprocess a = StartActor(exp, 1, 0);
  long long queued = 0;
  const auto deadline = Clock::now() + seconds(15);
  while (queued < 2000 && Clock::now() < deadline) {
    if (auto line = a.ReadLine(milliseconds(500))) queued = Field(*line, "transitions_queued");
  }
  ASSERT_GE(queued, 2000) << "the actor did not queue data while no learner was there";
  StartIngest();
  ASSERT_TRUE(ingest_->WaitUntil(
      [queued](const dds::IngestCounters& c) {
        return c.transitions >= static_cast<uint64_t>(queued);
      },
      seconds(15)));
  a.Signal(SIGTERM);
  EXPECT_EQ(a.Wait(), 0);
  const std::string last = LastLine(a);
  EXPECT_NE(last.find("\"stopping\":true"), std::string::npos) << last;
  EXPECT_EQ(Field(last, "transitions_dropped"), 0);
  EXPECT_EQ(Field(last, "transitions_queued"), 0);
  ASSERT_TRUE(ingest_->WaitUntil(
      [&](const dds::IngestCounters& c) {
        return c.transitions >= static_cast<uint64_t>(Field(last, "transitions_sent"));
      },
      seconds(10)));
  const dds::IngestCounters c = ingest_->counters();
  EXPECT_EQ(c.transitions, static_cast<uint64_t>(Field(last, "transitions_sent")));
  EXPECT_EQ(c.gaps, 0u);
}

}  // namespace
}  // namespace flotilla
