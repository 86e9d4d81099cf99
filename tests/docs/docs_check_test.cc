// Holds README.md and docs/ to the repository and to the built executables: every relative
// link and image exists, every link to a heading (`#anchor`) names one, and docs/cli.md names
// exactly the subcommands and flags that `--help` lists.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

std::string Read(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::stringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// stdout of build/bin/<binary> <args> --help.
std::string Help(const std::string& binary, const std::string& args) {
  const std::string cmd =
      std::string(FLOTILLA_BINARY_DIR) + "/bin/" + binary + " " + args + " --help 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  if (p == nullptr) return out;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof(buf), p)) > 0) out.append(buf, n);
  pclose(p);
  return out;
}

// The first word of each line of a `--help` section ("Options:", "Subcommands:").
std::vector<std::string> SectionWords(const std::string& help, const std::string& section) {
  std::vector<std::string> words;
  bool in = false;
  for (const std::string& line : Lines(help)) {
    if (line.rfind(section, 0) == 0) {
      in = true;
    } else if (in && !line.empty() && line[0] != ' ') {
      in = false;
    } else if (in && line.size() > 2 && line[0] == ' ' && line[1] == ' ' && line[2] != ' ') {
      words.push_back(line.substr(2, line.find(' ', 2) - 2));
    }
  }
  return words;
}

std::set<std::string> Flags(const std::string& text) {
  std::set<std::string> flags;
  const std::regex flag("--[a-z][a-z0-9-]*");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), flag); it != std::sregex_iterator();
       ++it) {
    flags.insert(it->str());
  }
  return flags;
}

// The flags `--help` lists as options (the first word of each option line), without --help.
std::set<std::string> HelpFlags(const std::string& help) {
  std::set<std::string> flags;
  for (const std::string& word : SectionWords(help, "Options:")) {
    for (const std::string& f : Flags(word)) {
      if (f != "--help") flags.insert(f);
    }
  }
  return flags;
}

// The pages a link check reads: README.md and every page under docs/.
std::vector<fs::path> Pages(const fs::path& root) {
  std::vector<fs::path> pages = {root / "README.md"};
  for (const auto& e : fs::recursive_directory_iterator(root / "docs")) {
    if (e.path().extension() == ".md") pages.push_back(e.path());
  }
  return pages;
}

// The anchors GitHub gives a page's ATX headings: lower case, spaces to '-', every other
// character but letters, digits, '-' and '_' dropped (non-ASCII ones too: the headings here
// use them only for dashes and signs), a repeated heading suffixed "-1", "-2".
std::set<std::string> Anchors(const std::string& text) {
  std::set<std::string> anchors;
  std::map<std::string, int> seen;
  bool fenced = false;
  for (const std::string& line : Lines(text)) {
    if (line.rfind("```", 0) == 0) fenced = !fenced;
    const size_t start = line.find_first_not_of('#');
    if (fenced || line.empty() || line[0] != '#' || start == std::string::npos ||
        line[start] != ' ') {
      continue;
    }
    std::string slug;
    const size_t end = line.find_last_not_of(' ');
    for (const char c : line.substr(start + 1, end - start)) {
      const auto u = static_cast<unsigned char>(c);
      if (u < 0x80 && (std::isalnum(u) || c == '-' || c == '_')) {
        slug += static_cast<char>(std::tolower(u));
      } else if (c == ' ') {
        slug += '-';
      }
    }
    const int n = seen[slug]++;
    anchors.insert(n == 0 ? slug : slug + "-" + std::to_string(n));
  }
  return anchors;
}

std::string Joined(const std::set<std::string>& s) {
  std::string out;
  for (const std::string& x : s) out += (out.empty() ? "" : " ") + x;
  return out;
}

std::set<std::string> Minus(const std::set<std::string>& a, const std::set<std::string>& b) {
  std::set<std::string> out;
  for (const std::string& x : a) {
    if (b.count(x) == 0) out.insert(x);
  }
  return out;
}

TEST(DocsCheck, EveryRelativeLinkAndImageExists) {
  const fs::path root(FLOTILLA_SOURCE_DIR);
  const std::vector<fs::path> pages = Pages(root);
  ASSERT_GT(pages.size(), 5u);
  // [text](target) and ![alt](target), the target up to a space or ')'.
  const std::regex link(R"(\]\(([^) ]+)[^)]*\))");
  int checked = 0;
  for (const fs::path& page : pages) {
    const std::string text = Read(page);
    for (auto it = std::sregex_iterator(text.begin(), text.end(), link);
         it != std::sregex_iterator(); ++it) {
      std::string target = (*it)[1].str();
      if (target.find("://") != std::string::npos || target.rfind("mailto:", 0) == 0 ||
          target[0] == '#') {
        continue;
      }
      target = target.substr(0, target.find('#'));
      ++checked;
      EXPECT_TRUE(fs::exists(page.parent_path() / target))
          << fs::relative(page, root).string() << ": link to '" << target
          << "', which does not exist";
    }
  }
  EXPECT_GT(checked, 20);
}

// A link to a heading, "[text](#anchor)" or "[text](page.md#anchor)", names one that exists.
TEST(DocsCheck, EveryLinkToAHeadingNamesOne) {
  const fs::path root(FLOTILLA_SOURCE_DIR);
  const std::regex link(R"(\]\(([^) ]*)#([^) ]+)\))");
  std::map<fs::path, std::set<std::string>> anchors;  // each page's, read once
  int checked = 0;
  for (const fs::path& page : Pages(root)) {
    const std::string text = Read(page);
    for (auto it = std::sregex_iterator(text.begin(), text.end(), link);
         it != std::sregex_iterator(); ++it) {
      const std::string file = (*it)[1].str();
      if (file.find("://") != std::string::npos) continue;
      const fs::path target = fs::weakly_canonical(file.empty() ? page : page.parent_path() / file);
      if (target.extension() != ".md" || !fs::exists(target)) continue;
      const auto [known, fresh] = anchors.try_emplace(target);
      if (fresh) known->second = Anchors(Read(target));
      ++checked;
      EXPECT_EQ(known->second.count((*it)[2].str()), 1u)
          << fs::relative(page, root).string() << ": link to '" << file << "#" << (*it)[2].str()
          << "', a heading that does not exist";
    }
  }
  EXPECT_GT(checked, 0);
}

// docs/cli.md's table has one row per command, "| `flotilla CMD FLAGS...` | what it does |".
// Each flag of the usage cell must exist in `flotilla CMD --help`, and each flag that `--help`
// lists must appear in the row.
TEST(DocsCheck, CliDocsNameEveryCommandAndFlagOfHelpAndNoOther) {
  const std::vector<std::string> doc = Lines(Read(fs::path(FLOTILLA_SOURCE_DIR) / "docs/cli.md"));
  // Each command's --help, run once: a subcommand-less command's is the one its row needs.
  std::map<std::string, std::string> commands;
  for (const std::string& c : SectionWords(Help("flotilla", ""), "Subcommands:")) {
    const std::string help = Help("flotilla", c);
    const std::vector<std::string> subs = SectionWords(help, "Subcommands:");
    if (subs.empty()) commands[c] = help;
    for (const std::string& s : subs) commands[c + " " + s] = Help("flotilla", c + " " + s);
  }
  ASSERT_GE(commands.size(), 12u);
  std::set<std::string> documented;
  for (const std::string& line : doc) {
    if (line.rfind("| `flotilla ", 0) != 0) continue;
    const std::string usage = line.substr(2, line.find(" | ") - 2);
    for (const auto& [c, help_text] : commands) {
      const std::string head = "`flotilla " + c;
      if (usage.rfind(head, 0) == 0 && (usage[head.size()] == ' ' || usage[head.size()] == '`')) {
        documented.insert(c);
        const std::set<std::string> help = HelpFlags(help_text);
        EXPECT_EQ(Joined(Minus(Flags(usage), help)), "")
            << "docs/cli.md names flags that `flotilla " << c << " --help` does not have";
        EXPECT_EQ(Joined(Minus(help, Flags(line))), "")
            << "`flotilla " << c << " --help` has flags that its row in docs/cli.md leaves out";
      }
    }
  }
  for (const auto& [c, help_text] : commands) {
    EXPECT_EQ(documented.count(c), 1u) << "`flotilla " << c << "` has no row in docs/cli.md";
  }
}

// The process sections, "## The learner process (`flotilla-learner`)": the flags of the
// section's usage block exist in `--help`, and every flag of `--help` appears in the section.
TEST(DocsCheck, ProcessSectionsNameEveryFlagOfHelpAndNoOther) {
  const std::vector<std::string> doc = Lines(Read(fs::path(FLOTILLA_SOURCE_DIR) / "docs/cli.md"));
  for (const std::string& binary : std::vector<std::string>{"flotilla-learner", "flotilla-actor"}) {
    std::string section, usage;
    bool in = false, in_block = false, block_done = false;
    for (const std::string& line : doc) {
      if (line.rfind("## ", 0) == 0) in = line.find("(`" + binary + "`)") != std::string::npos;
      if (!in) continue;
      section += line + "\n";
      if (line.rfind("```", 0) == 0) {
        block_done = block_done || in_block;
        in_block = !in_block;
      } else if (in_block && !block_done) {
        usage += line + "\n";
      }
    }
    ASSERT_FALSE(usage.empty()) << "docs/cli.md has no usage block for " << binary;
    const std::set<std::string> help = HelpFlags(Help(binary, ""));
    ASSERT_GT(help.size(), 5u) << binary;
    EXPECT_EQ(Joined(Minus(Flags(usage), help)), "")
        << "docs/cli.md names flags that `" << binary << " --help` does not have";
    EXPECT_EQ(Joined(Minus(help, Flags(section))), "")
        << "`" << binary << " --help` has flags that docs/cli.md leaves out";
  }
}

}  // namespace
