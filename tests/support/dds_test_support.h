#pragma once

#include <cstdint>
#include <string>

namespace flotilla::testing {

// A DDS domain for this test process (1 + pid % 200). Two tests that happen to share one
// are still kept apart by their run partitions (UniqueRun).
uint32_t TestDomain();
// A run name no other test process uses: tag + pid.
std::string UniqueRun(const std::string& tag);

// A fresh directory under /tmp, removed with everything in it at destruction.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// Writes an experiment for deploy/configs/<scenario> into dir; `actor_fields` goes inside
// its actor { } block. Returns the file's path.
std::string WriteExperiment(const TempDir& dir, const std::string& scenario,
                            const std::string& actor_fields);

// A file's bytes, or "" when it cannot be read.
std::string ReadFileBytes(const std::string& path);
std::string ActorBinary();     // build/bin/flotilla-actor
std::string FlotillaBinary();  // build/bin/flotilla

}  // namespace flotilla::testing
