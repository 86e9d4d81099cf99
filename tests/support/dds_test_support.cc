#include "tests/support/dds_test_support.h"

#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <iterator>

namespace flotilla::testing {

uint32_t TestDomain() { return 1 + static_cast<uint32_t>(getpid()) % 200; }

std::string UniqueRun(const std::string& tag) { return tag + "-" + std::to_string(getpid()); }

TempDir::TempDir() {
  char tmpl[] = "/tmp/flotilla_test_XXXXXX";
  path_ = mkdtemp(tmpl);
}

TempDir::~TempDir() { std::system(("rm -rf '" + path_ + "'").c_str()); }

std::string WriteExperiment(const TempDir& dir, const std::string& scenario,
                            const std::string& actor_fields) {
  const std::string path = dir.path() + "/experiment.textproto";
  std::ofstream(path) << "name: \"test\"\n"
                      << "scenario_file: \"" << FLOTILLA_SOURCE_DIR << "/deploy/configs/"
                      << scenario << "\"\n"
                      << "actor { " << actor_fields << " }\n"
                      << "policy { hidden: 16 hidden: 16 }\n";
  return path;
}

std::string ReadFileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

std::string ActorBinary() { return std::string(FLOTILLA_BINARY_DIR) + "/bin/flotilla-actor"; }
std::string FlotillaBinary() { return std::string(FLOTILLA_BINARY_DIR) + "/bin/flotilla"; }

}  // namespace flotilla::testing
