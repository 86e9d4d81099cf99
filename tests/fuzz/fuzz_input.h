#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>

namespace flotilla::fuzz {

// Writes one fuzz input to a file of this process (the loaders under test take paths) and
// returns its path; the same file is rewritten for every input.
inline std::string WriteInput(const uint8_t* data, size_t size, const std::string& name) {
  const std::string path = "/tmp/flotilla-fuzz-" + std::to_string(getpid()) + "-" + name;
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

}  // namespace flotilla::fuzz
