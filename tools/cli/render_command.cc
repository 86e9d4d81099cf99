#include <iostream>
#include <memory>
#include <string>

#include "common/log.h"
#include "sim/episode_image.h"
#include "sim/scenario.h"
#include "sim/trajectory.h"
#include "tools/cli/commands.h"
#include "tools/cli/controller_flag.h"

namespace flotilla::tools {
namespace {

struct RenderFlags {
  ControllerFlags which;
  std::string out = "traj.png";
  int size = 800;
};

int RunRender(const RenderFlags& f) {
  Result<ControlledScenario> loaded = LoadControlled(f.which);
  if (!loaded.ok()) return log::Fail(loaded.status());
  ControlledScenario* setup = &loaded.value();
  const sim::ScenarioConfig& scenario = setup->scenario;
  const sim::Trajectory t = sim::RecordEpisode(scenario, *setup->controller, f.which.seed);
  const std::string caption =
      scenario.name + "  controller " + (f.which.policies.empty() ? f.which.controller : "policy") +
      "  seed " + std::to_string(f.which.seed) + "  steps " + std::to_string(t.frames.size() - 1) +
      (t.success ? "  success" : "  not solved") + "  USV contact steps " +
      std::to_string(t.usv_collision_steps.size()) + "  obstacle contact steps " +
      std::to_string(t.obstacle_collision_steps.size());
  if (Status s = sim::WriteEpisodePng(scenario, t, caption, f.size, f.out); !s.ok()) {
    return log::Fail(s);
  }
  std::cout << "wrote " << f.out << " (" << t.frames.size() - 1 << " steps, "
            << (t.success ? "success" : "not solved") << ")\n";
  return kExitOk;
}

}  // namespace

void AddRenderCommand(CLI::App& app, int* exit_code) {
  auto flags = std::make_shared<RenderFlags>();
  CLI::App* cmd = app.add_subcommand("render", "Draw one episode's trajectories to a PNG");
  AddControllerFlags(cmd, &flags->which, "episode seed", /*max_policies=*/1);
  cmd->add_option("--out", flags->out, "output PNG")->capture_default_str();
  cmd->add_option("--size", flags->size, "image width and height, pixels")
      ->capture_default_str()
      ->check(CLI::Range(100, 8000));
  cmd->callback([flags, exit_code] { *exit_code = RunRender(*flags); });
}

}  // namespace flotilla::tools
