// The layering of ../shared/design.md ("where things live", "may use"), held against the
// #include lines of every source file: a crossing fails naming the file, the line and the
// rule it breaks.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace {

// A part of the tree: its folder prefix and the prefixes of the includes it may use.
// Quoted includes are project paths; angle-bracket ones are libraries.
struct Part {
  std::string folder;
  std::vector<std::string> may_use;           // quoted-include prefixes
  std::vector<std::string> forbidden_system;  // <...> prefixes it may not include
  std::vector<std::string> forbidden;         // quoted-include prefixes it may not use after all
};

const std::vector<Part>& Parts() {
  // The most specific folder is listed first; a file belongs to the first that matches.
  static const std::vector<Part> parts = {
      {"common/dds/", {"common/", "idl/"}, {"torch/", "ATen/", "c10/", "Eigen/"}, {}},
      // The base, the simulator and the policy sit below the transport.
      {"common/",
       {"common/", "idl/"},
       {"torch/", "ATen/", "c10/", "dds/", "Eigen/"},
       {"common/dds/", "idl/messages.h"}},
      {"sim/",
       {"sim/", "common/", "idl/"},
       {"torch/", "ATen/", "c10/", "dds/"},
       {"common/dds/", "idl/messages.h"}},
      {"policy/",
       {"policy/", "sim/", "common/", "idl/"},
       {"torch/", "ATen/", "c10/", "dds/"},
       {"common/dds/", "idl/messages.h"}},
      {"actor/", {"actor/", "policy/", "sim/", "common/", "idl/"}, {"torch/", "ATen/", "c10/"}, {}},
      // The Python module binds the simulator, the policy runtime and the evaluation.
      {"python/",
       {"python/", "policy/", "sim/", "common/", "idl/"},
       {"torch/", "ATen/", "c10/", "dds/"},
       {"common/dds/", "idl/messages.h"}},
      {"learner/", {"learner/", "policy/", "sim/", "common/", "idl/"}, {}, {}},
      // tools/ by role. Only the benchmarks may use LibTorch (bench learner times the
      // trainer's step); a process main reaches the learner only through learner/. Chaos code
      // (tools/chaos/) is reached only by `flotilla soak` itself and the tests.
      {"tools/process/",
       {"tools/process/", "actor/", "learner/", "policy/", "sim/", "common/", "idl/"},
       {"torch/", "ATen/", "c10/"},
       {}},
      {"tools/netns/", {"tools/netns/", "common/", "idl/"}, {"torch/", "ATen/", "c10/"}, {}},
      {"tools/chaos/",
       {"tools/chaos/", "tools/cli/commands.h", "tools/process/", "tools/netns/", "actor/",
        "learner/", "policy/", "sim/", "common/", "idl/"},
       {"torch/", "ATen/", "c10/"},
       {}},
      {"tools/bench/",
       {"tools/bench/", "tools/cli/commands.h", "tools/cli/learning_curve.h", "tools/process/",
        "tools/netns/", "actor/", "learner/", "policy/", "sim/", "common/", "idl/"},
       {},
       {}},
      {"tools/job/",
       {"tools/job/", "tools/cli/commands.h", "common/", "idl/"},
       {"torch/", "ATen/", "c10/"},
       {}},
      {"tools/cli/",
       {"tools/cli/", "tools/process/", "actor/", "learner/", "policy/", "sim/", "common/", "idl/"},
       {"torch/", "ATen/", "c10/"},
       {}},
      // Every tools file lives in a role folder: one at the top may include nothing of ours.
      {"tools/", {}, {"torch/", "ATen/", "c10/"}, {}},
  };
  return parts;
}

bool StartsWith(const std::string& s, const std::string& prefix) {
  return s.compare(0, prefix.size(), prefix) == 0;
}

std::vector<std::string> Violations(const std::string& root) {
  std::vector<std::string> out;
  for (const Part& part : Parts()) {
    const std::filesystem::path dir = std::filesystem::path(root) / part.folder;
    if (!std::filesystem::exists(dir)) {
      out.push_back(part.folder + ": folder missing");
      continue;
    }
    for (const auto& entry : std::filesystem::recursive_directory_iterator(dir)) {
      const std::string ext = entry.path().extension().string();
      if (ext != ".h" && ext != ".cc") continue;
      const std::string rel = std::filesystem::relative(entry.path(), root).string();
      // The file belongs to the most specific part listed first.
      const Part* owner = nullptr;
      for (const Part& p : Parts()) {
        if (StartsWith(rel, p.folder)) {
          owner = &p;
          break;
        }
      }
      if (owner != &part) continue;
      std::ifstream in(entry.path());
      std::string line;
      for (int n = 1; std::getline(in, line); ++n) {
        const size_t at = line.find("#include");
        if (at == std::string::npos || line.find_first_not_of(" \t") != at) continue;
        const size_t open = line.find_first_of("\"<", at);
        if (open == std::string::npos) continue;
        const char close = line[open] == '"' ? '"' : '>';
        const size_t end = line.find(close, open + 1);
        if (end == std::string::npos) continue;
        const std::string inc = line.substr(open + 1, end - open - 1);
        const std::string where = rel + ":" + std::to_string(n) + ": #include " +
                                  line.substr(open, end - open + 1) + ": ";
        if (close == '>') {
          for (const std::string& bad : part.forbidden_system) {
            if (StartsWith(inc, bad))
              out.push_back(where + part.folder + " may not use <" + bad + ">");
          }
          continue;
        }
        bool allowed = false;
        for (const std::string& ok : part.may_use) allowed = allowed || StartsWith(inc, ok);
        for (const std::string& bad : part.forbidden) allowed = allowed && !StartsWith(inc, bad);
        if (!allowed) out.push_back(where + part.folder + " may not use it (see design.md)");
      }
    }
  }
  return out;
}

TEST(IncludeRulesTest, NoIncludeCrossesAForbiddenEdge) {
  const std::vector<std::string> v = Violations(FLOTILLA_SOURCE_DIR);
  std::string report;
  for (const std::string& s : v) report += "\n  " + s;
  EXPECT_TRUE(v.empty()) << v.size() << " forbidden include(s):" << report;
}

}  // namespace
