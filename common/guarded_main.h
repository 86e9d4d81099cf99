#pragma once

#include <exception>
#include <iostream>

namespace flotilla {

// Runs a program's main body and turns an escaped exception into a one-line error and exit
// code 1 instead of a crash.
template <typename Main>
int GuardedMain(Main main_body, int argc, char** argv) {
  try {
    return main_body(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
  } catch (...) {
    std::cerr << "error: unknown exception\n";
  }
  return 1;
}

}  // namespace flotilla
