// TrainSupervisor against learner stand-ins: shell processes that print progress records
// and die by SIGABRT at a chosen point, as a learner with a corrupted heap did.
#include "tools/cli/train_supervisor.h"

#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include <sys/stat.h>

#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/dds_test_support.h"

namespace flotilla::tools {
namespace {

// The shell lines of a stand-in: each record is one JSON line as the learner prints it.
std::string Record(const std::string& event) {
  return "echo '{\"event\":\"" + event + "\",\"updates\":100}'; ";
}
const char* const kAbort = "kill -ABRT $$; ";
// A stand-in that, as the learner does, installs its stop handler (`on_term`, run on
// SIGTERM) before it prints anything, prints `records`, then waits for the signal: `wait`
// on an idle child returns as soon as a trapped signal arrives.
std::string StopsOnTerm(const std::string& on_term, const std::string& records) {
  return "tail -f /dev/null > /dev/null & idle=$!; on_term() { kill $idle; " + on_term +
         "}; trap on_term TERM; " + records + "wait $idle";
}

std::vector<std::string> Shell(const std::string& script) {
  return {"/bin/sh", "-c", "ulimit -c 0; " + script};
}

// Captures what the supervisor logs (spdlog's default logger) for the test to read.
class TrainSupervisorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    previous_ = spdlog::default_logger();
    spdlog::set_default_logger(std::make_shared<spdlog::logger>(
        "test", std::make_shared<spdlog::sinks::ostream_sink_mt>(log_)));
  }
  void TearDown() override { spdlog::set_default_logger(previous_); }
  std::string logged() const { return log_.str(); }

  // Runs the supervisor on `first` (then `restart` for every restart), no actors.
  SupervisorResult RunOn(const std::string& first, const std::string& restart, int restarts,
                         TrainSupervisor::OnRecord on_record, int learners = 1) {
    SupervisedRun run;
    run.learners = learners;
    run.learner_args = Shell(first);
    if (!restart.empty()) run.learner_restart_args = [restart] { return Shell(restart); };
    run.max_learner_restarts = restarts;
    TrainSupervisor supervisor(run, std::move(on_record));
    Result<SupervisorResult> r = supervisor.Run(stop_);
    EXPECT_TRUE(r.ok()) << r.status().message();
    return r.ok() ? r.value() : SupervisorResult{};
  }

  StopSignal stop_;
  std::ostringstream log_;
  std::shared_ptr<spdlog::logger> previous_;
};

bool Never(const learner::ProgressRecord&) { return false; }
bool AtEval(const learner::ProgressRecord& r) { return r.event == "eval"; }

TEST_F(TrainSupervisorTest, ALearnerThatAbortsAfterItsFinalRecordHasFinishedItsRun) {
  int records = 0;
  const SupervisorResult r =
      RunOn(Record("start") + Record("final") + kAbort, Record("final"), 3,
            [&](const learner::ProgressRecord&) { return ++records, false; });
  EXPECT_TRUE(r.learner_done);
  EXPECT_EQ(r.learner_exit, 128 + SIGABRT);
  EXPECT_EQ(r.learner_restarts, 0);  // nothing was left to resume
  EXPECT_EQ(records, 2);
  EXPECT_NE(logged().find("the learner died by SIGABRT"), std::string::npos) << logged();
  EXPECT_NE(logged().find("after writing its final checkpoint"), std::string::npos) << logged();
}

TEST_F(TrainSupervisorTest, ALearnerThatAbortsBeforeItsFinalRecordIsResumed) {
  const SupervisorResult r =
      RunOn(Record("start") + kAbort, Record("resumed") + Record("final"), 3, Never);
  EXPECT_TRUE(r.learner_done);
  EXPECT_EQ(r.learner_exit, 0);
  EXPECT_EQ(r.learner_restarts, 1);
  EXPECT_NE(logged().find("the learner died by SIGABRT"), std::string::npos) << logged();
  EXPECT_NE(logged().find("resuming it from its checkpoint (1 of 3)"), std::string::npos)
      << logged();
}

TEST_F(TrainSupervisorTest, AnAbortBeforeTheFinalRecordCountsAgainstTheRestarts) {
  const SupervisorResult r = RunOn(Record("start") + kAbort, Record("resumed") + kAbort, 2, Never);
  EXPECT_FALSE(r.learner_done);
  EXPECT_EQ(r.learner_exit, 128 + SIGABRT);
  EXPECT_EQ(r.learner_restarts, 2);
  EXPECT_NE(logged().find("after 2 restart(s) of at most 2"), std::string::npos) << logged();
}

// A promotion: the supervisor asks the learner to stop (SIGTERM); it writes its final
// record, then aborts as it tears down.
TEST_F(TrainSupervisorTest, ALearnerAskedToStopThatAbortsAfterItsFinalRecordHasFinished) {
  const SupervisorResult r =
      RunOn(StopsOnTerm(Record("final") + kAbort, Record("start") + Record("eval")), "", 3, AtEval);
  EXPECT_TRUE(r.learner_done);
  EXPECT_TRUE(r.finished_on_request);
  EXPECT_EQ(r.learner_exit, 128 + SIGABRT);
  EXPECT_EQ(r.learner_restarts, 0);
}

// Asked to stop, it aborts before its final checkpoint: the resumed learner is asked again,
// once it runs, and ends cleanly.
TEST_F(TrainSupervisorTest, ALearnerAskedToStopThatAbortsBeforeItsFinalRecordIsResumedAndAsked) {
  const SupervisorResult r =
      RunOn(StopsOnTerm(kAbort, Record("start") + Record("eval")),
            StopsOnTerm(Record("final") + "exit 0; ", Record("resumed")), 3, AtEval);
  EXPECT_TRUE(r.learner_done);  // only a SIGTERM makes the second stand-in write "final"
  EXPECT_TRUE(r.finished_on_request);
  EXPECT_EQ(r.learner_exit, 0);
  EXPECT_EQ(r.learner_restarts, 1);
}

TEST_F(TrainSupervisorTest, ALearnerThatFailsWithAnExitCodeIsNotResumed) {
  const SupervisorResult r = RunOn(Record("start") + "exit 1", Record("final"), 3, Never);
  EXPECT_FALSE(r.learner_done);
  EXPECT_EQ(r.learner_exit, 1);
  EXPECT_EQ(r.learner_restarts, 0);
  EXPECT_EQ(logged().find("died by"), std::string::npos) << logged();
}

// Stand-ins of a group of two: sh -c SCRIPT gets "--rank R --group-store ADDR" as $0..$3, so
// $1 is the rank and $3 the store.
std::string ByRank(const std::string& rank0, const std::string& rank1) {
  return "if [ \"$1\" = 0 ]; then " + rank0 + "else " + rank1 + "fi";
}
std::string GroupRecord(int port) {
  return "echo '{\"event\":\"group\",\"rank\":0,\"world_size\":2,\"store_port\":" +
         std::to_string(port) + "}'; ";
}

TEST_F(TrainSupervisorTest, TheOtherRanksStartOnceRankZeroNamesItsStoreAndJoinIt) {
  testing::TempDir dir;
  const std::string seen = dir.path() + "/rank1_args";
  int records = 0;
  const SupervisorResult r = RunOn(
      ByRank(GroupRecord(4321) + Record("start") + Record("final") + "exit 0; ",
             "echo \"$0 $1 $2 $3\" > '" + seen + "'; exit 0; "),
      "", 3, [&](const learner::ProgressRecord&) { return ++records, false; }, 2);
  EXPECT_TRUE(r.learner_done);
  EXPECT_EQ(r.group_store_port, 4321);
  EXPECT_EQ(records, 2);  // the group record is the supervisor's, not a progress line
  std::ifstream in(seen);
  std::string args;
  std::getline(in, args);
  EXPECT_EQ(args, "--rank 1 --group-store 127.0.0.1:4321");
}

// Rank 1 dies by SIGKILL; rank 0 then fails on its next all-reduce (here: once rank 1 has
// opened the fifo, so the order is fixed) with an exit code. The group is resumed as one.
TEST_F(TrainSupervisorTest, ARankKilledBySignalResumesTheWholeGroup) {
  testing::TempDir dir;
  const std::string fifo = dir.path() + "/rank1_died";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  const SupervisorResult r = RunOn(
      ByRank(GroupRecord(4321) + Record("start") + "read x < '" + fifo + "'; exit 1; ",
             "echo > '" + fifo + "'; kill -KILL $$; "),
      ByRank(GroupRecord(4322) + Record("resumed") + Record("final") + "exit 0; ", "exit 0; "), 3,
      Never, 2);
  EXPECT_TRUE(r.learner_done);
  EXPECT_EQ(r.learner_restarts, 1);
  EXPECT_EQ(r.group_store_port, 4322);
  EXPECT_NE(logged().find("learner rank 1 died by SIGKILL"), std::string::npos) << logged();
  EXPECT_NE(logged().find("resuming every rank from its checkpoint (1 of 3)"), std::string::npos)
      << logged();
}

}  // namespace
}  // namespace flotilla::tools
