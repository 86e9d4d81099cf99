#pragma once

#include <exception>
#include <iostream>

#include "common/exit_code.h"

namespace flotilla {

// Runs a program's main body and turns an escaped exception into a one-line error and
// kExitFailure instead of a crash.
template <typename Main>
int GuardedMain(Main main_body, int argc, char** argv) {
  try {
    return main_body(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << argv[0] << ": error: " << e.what() << "\n";
  } catch (...) {
    std::cerr << argv[0] << ": error: unknown exception\n";
  }
  return kExitFailure;
}

}  // namespace flotilla
