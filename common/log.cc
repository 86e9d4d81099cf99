#include "common/log.h"

#include <spdlog/sinks/stdout_sinks.h>

namespace flotilla::log {

void Init(const std::string& process_name) {
  // stderr, unbuffered and uncoloured: these lines are read by people and by the tests.
  auto logger = spdlog::stderr_logger_mt(process_name);
  logger->set_pattern("%n: %l: %v");
  logger->flush_on(spdlog::level::info);
  spdlog::set_default_logger(logger);
}

int Fail(const Status& s) {
  Error("{}", s.message());
  return ExitCode(s);
}

}  // namespace flotilla::log
