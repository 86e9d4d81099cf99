// flotilla: the user-facing tool (eval, render, bench; train/plot/top come with the learner).
#include <CLI/CLI.hpp>

#include <exception>
#include <iostream>

#include "common/guarded_main.h"

#include "actor/tools/commands.h"
#include "learner/tools/commands.h"
#include "sim/tools/commands.h"

namespace {

int Run(int argc, char** argv) {
  CLI::App app{"flotilla: train, evaluate and inspect fleets of USVs (MADDPG over DDS)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "flotilla 0.1.0");
  int exit_code = flotilla::tools::kExitOk;
  flotilla::tools::AddTrainCommand(app, &exit_code);
  flotilla::tools::AddEvalCommand(app, &exit_code);
  flotilla::tools::AddRenderCommand(app, &exit_code);
  CLI::App* bench = flotilla::tools::AddBenchCommand(app, &exit_code);
  flotilla::tools::AddBenchActorCommand(*bench, &exit_code);
  flotilla::tools::AddBenchTransportCommand(*bench, &exit_code);
  flotilla::tools::AddBenchLearnerCommand(*bench, &exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "error: " << e.what() << " (see flotilla --help)\n";
    return flotilla::tools::kExitBadInput;
  }
  return exit_code;
}

}  // namespace

int main(int argc, char** argv) { return flotilla::GuardedMain(Run, argc, argv); }
