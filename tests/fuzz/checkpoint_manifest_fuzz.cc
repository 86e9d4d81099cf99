// A checkpoint's manifest.textproto, as a resumed learner reads it: Checkpointer::Restore
// refuses a damaged or foreign manifest naming the file, or restores the run's counters,
// the rate limiter and a replay table from files the manifest vouches for. The trainer's
// archive needs LibTorch: here a part that only reads the file it is given. The part files
// of make_fuzz_seeds' checkpoint (FUZZ_CHECKPOINT_FILES, set by deploy/run.sh fuzz) are
// copied beside the manifest, so its seed manifest gets past the file checks.
#include <unistd.h>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "common/experiment.h"
#include "learner/checkpoint.h"
#include "learner/rate_limiter.h"
#include "learner/replay_table.h"
#include "sim/env_spec.h"
#include "sim/scenario.h"
#include "tests/fuzz/fuzz_input.h"

namespace {

using namespace flotilla;

class ReadOnlyPart : public learner::Saveable {
 public:
  Status Save(const std::string&, FileDigest*) const override { return Status::Ok(); }
  Status Restore(const std::string& path) override {
    std::ifstream in(path, std::ios::binary);
    return in ? Status::Ok() : Status::Io(path + ": cannot open");
  }
};

struct Fixture {
  ExperimentConfig experiment;
  sim::ScenarioConfig scenario;
  std::string dir;
};

const Fixture& TheFixture() {
  static const Fixture* f = [] {
    auto* x = new Fixture;
    x->experiment = LoadExperiment(std::string(FLOTILLA_SOURCE_DIR) +
                                   "/deploy/configs/experiment_paper_2usv.textproto")
                        .value();
    x->scenario = sim::LoadScenario(x->experiment.scenario_path).value();
    x->dir = "/tmp/flotilla-fuzz-" + std::to_string(getpid()) + "-checkpoint";
    std::filesystem::create_directories(x->dir);
    if (const char* files = std::getenv("FUZZ_CHECKPOINT_FILES")) {
      for (const auto& e : std::filesystem::directory_iterator(files)) {
        std::filesystem::copy_file(e.path(), x->dir + "/" + e.path().filename().string(),
                                   std::filesystem::copy_options::overwrite_existing);
      }
    }
    return x;
  }();
  return *f;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const Fixture& f = TheFixture();
  std::ofstream(f.dir + "/manifest.textproto", std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  learner::Checkpointer checkpointer(f.dir, f.experiment, f.scenario);
  ReadOnlyPart trainer;
  learner::ReplayTable replay(sim::MakeEnvSpec(f.scenario), 1024, 1);
  learner::RateLimiter limiter(f.experiment.learner.limiter, 64);
  learner::RunCounters run;
  (void)checkpointer.Restore({&trainer, &replay, &limiter, &run});
  return 0;
}
