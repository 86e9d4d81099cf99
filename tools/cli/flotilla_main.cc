// flotilla: the user-facing tool: train, eval, render, plot, top, bench.
#include <CLI/CLI.hpp>

#include <exception>
#include <iostream>

#include "common/guarded_main.h"

#include "common/log.h"
#include "tools/cli/commands.h"

namespace {

int Run(int argc, char** argv) {
  flotilla::log::Init("flotilla");
  CLI::App app{"flotilla: train, evaluate and inspect fleets of USVs (MADDPG over DDS)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "flotilla 0.1.0");
  int exit_code = flotilla::kExitOk;
  flotilla::tools::AddTrainCommand(app, &exit_code);
  flotilla::tools::AddEvalCommand(app, &exit_code);
  flotilla::tools::AddRenderCommand(app, &exit_code);
  flotilla::tools::AddPlotCommand(app, &exit_code);
  flotilla::tools::AddTopCommand(app, &exit_code);
  flotilla::tools::AddDdsConfigCommand(app, &exit_code);
  flotilla::tools::AddJobCommand(app, &exit_code);
  flotilla::tools::AddSoakCommand(app, &exit_code);
  CLI::App* bench = flotilla::tools::AddBenchCommand(app, &exit_code);
  flotilla::tools::AddBenchActorCommand(*bench, &exit_code);
  flotilla::tools::AddBenchTransportCommand(*bench, &exit_code);
  flotilla::tools::AddBenchLearnerCommand(*bench, &exit_code);
  flotilla::tools::AddBenchScaleCommand(*bench, &exit_code);
  flotilla::tools::AddBenchLearnCommand(*bench, &exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    return flotilla::log::Fail(
        flotilla::Status::BadInput(std::string(e.what()) + " (see flotilla --help)"));
  }
  return exit_code;
}

}  // namespace

int main(int argc, char** argv) { return flotilla::GuardedMain(Run, argc, argv); }
