// The main of a fuzz target in builds without libFuzzer: runs LLVMFuzzerTestOneInput once on
// every file named on the command line (a folder stands for every file under it), so every
// build compiles the targets and the suite replays their seeds and regressions. A crash or
// a sanitizer report fails the run; no input at all fails it too, so an empty corpus cannot
// pass. Usage: TARGET PATH...
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <system_error>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

namespace {

// The files under each argument, sorted so that every run replays them in the same order.
std::vector<std::string> InputFiles(int argc, char** argv, bool* ok) {
  namespace fs = std::filesystem;
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i) {
    std::error_code ec;
    const fs::path path = argv[i];
    if (fs::is_regular_file(path, ec)) {
      files.push_back(path.string());
    } else if (fs::is_directory(path, ec)) {
      for (const auto& e : fs::recursive_directory_iterator(path, ec)) {
        if (e.is_regular_file()) files.push_back(e.path().string());
      }
    } else {
      std::fprintf(stderr, "%s: no such file or folder\n", argv[i]);
      *ok = false;
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s PATH...  (files or folders of inputs to replay)\n", argv[0]);
    return 2;
  }
  bool ok = true;
  const std::vector<std::string> files = InputFiles(argc, argv, &ok);
  if (!ok) return 2;
  if (files.empty()) {
    std::fprintf(stderr, "%s: no input files under the given paths\n", argv[0]);
    return 1;
  }
  for (const std::string& f : files) {
    std::ifstream in(f, std::ios::binary);
    const std::vector<char> bytes((std::istreambuf_iterator<char>(in)),
                                  std::istreambuf_iterator<char>());
    LLVMFuzzerTestOneInput(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
  }
  std::printf("%s: %zu inputs replayed\n", argv[0], files.size());
  return 0;
}
