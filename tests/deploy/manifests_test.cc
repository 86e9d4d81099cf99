// deploy/k8s and deploy/systemd hold commands a cluster engine runs for us; Kubernetes and
// systemd are not here, so each command is run as it would be (paths of the image mapped
// onto the build) with --dry-run, and the ConfigMap's DDS configuration carries a real
// training between two namespace hosts that find the learner by its Service DNS name.
#include <gtest/gtest.h>
#include <signal.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "common/subprocess.h"
#include "tests/support/dds_test_support.h"
#include "tests/support/json_support.h"
#include "tools/netns/netns_hosts.h"

namespace flotilla {
namespace {

const std::string kSource = FLOTILLA_SOURCE_DIR;
const std::string kBinary = FLOTILLA_BINARY_DIR;

std::vector<YAML::Node> Manifests() {
  std::vector<YAML::Node> docs;
  for (const auto& entry : std::filesystem::directory_iterator(kSource + "/deploy/k8s")) {
    if (entry.path().extension() != ".yaml") continue;
    for (const YAML::Node& d : YAML::LoadAllFromFile(entry.path().string())) {
      if (d && d.IsMap()) docs.push_back(d);
    }
  }
  return docs;
}

std::map<std::string, std::string> ConfigMapData(const std::vector<YAML::Node>& docs) {
  std::map<std::string, std::string> data;
  for (const YAML::Node& d : docs) {
    if (d["kind"].as<std::string>() != "ConfigMap") continue;
    for (const auto& kv : d["data"]) data[kv.first.as<std::string>()] = kv.second.as<std::string>();
  }
  return data;
}

// The image's paths onto this build: /opt/flotilla/bin -> build/bin, /opt/flotilla/deploy
// -> deploy/, the run volume -> a temporary folder.
std::string MapPath(std::string arg, const std::string& scratch) {
  arg = std::regex_replace(arg, std::regex("^/opt/flotilla/bin/"), kBinary + "/bin/");
  arg = std::regex_replace(arg, std::regex("^/opt/flotilla/deploy/"), kSource + "/deploy/");
  arg = std::regex_replace(arg, std::regex("^/var/lib/flotilla"), scratch);
  return arg;
}

// Runs argv with --dry-run; returns (exit code, stdout and stderr).
std::pair<int, std::string> DryRun(std::vector<std::string> argv) {
  std::string cmd;
  for (const std::string& a : argv) cmd += "'" + a + "' ";
  auto p = Subprocess::Spawn({"/bin/sh", "-c", cmd + "--dry-run 2>&1"}, true);
  if (!p.ok()) return {-1, p.status().message()};
  std::string out = p.value().ReadAll();
  return {p.value().Wait(), out};
}

TEST(ManifestsTest, EveryContainerCommandIsARealBinaryWithFlagsItAccepts) {
  const std::vector<YAML::Node> docs = Manifests();
  const std::map<std::string, std::string> config = ConfigMapData(docs);
  ASSERT_TRUE(config.count("cyclonedds.xml"));
  testing::TempDir scratch;
  int containers = 0;
  std::map<std::string, std::string> kinds;  // component -> kind
  for (const YAML::Node& d : docs) {
    const std::string kind = d["kind"].as<std::string>();
    if (kind != "StatefulSet" && kind != "Deployment") continue;
    kinds[d["metadata"]["labels"]["app.kubernetes.io/component"].as<std::string>()] = kind;
    for (const YAML::Node& c : d["spec"]["template"]["spec"]["containers"]) {
      ++containers;
      std::map<std::string, std::string> env;
      for (const YAML::Node& e : c["env"]) {
        const std::string name = e["name"].as<std::string>();
        if (e["value"]) env[name] = e["value"].as<std::string>();
        if (e["valueFrom"] && e["valueFrom"]["fieldRef"]) {
          env[name] = "127.0.0.1";  // the pod's own address (status.podIP)
        } else if (e["valueFrom"]) {
          const std::string key = e["valueFrom"]["configMapKeyRef"]["key"].as<std::string>();
          ASSERT_TRUE(config.count(key)) << name << " names ConfigMap key " << key;
          env[name] = config.at(key);
        }
      }
      EXPECT_EQ(env["CYCLONEDDS_URI"], "file:///etc/flotilla/cyclonedds.xml");
      std::vector<std::string> argv;
      for (const YAML::Node& a : c["command"]) {
        std::string arg = a.as<std::string>();
        for (const auto& [name, value] : env) {
          arg = std::regex_replace(arg, std::regex("\\$\\(" + name + "\\)"), value);
        }
        argv.push_back(MapPath(arg, scratch.path()));
      }
      ASSERT_FALSE(argv.empty());
      EXPECT_TRUE(std::filesystem::exists(argv[0])) << argv[0];
      auto [code, out] = DryRun(argv);
      EXPECT_EQ(code, 0) << out;
      EXPECT_NE(out.find("would"), std::string::npos) << out;
      if (kind == "StatefulSet") {
        // As pod 1 of a StatefulSet of 2 learners: its environment places it in the group
        // (FLOTILLA_RANK stands for the ordinal its host name would end in).
        std::vector<std::string> ranked = {"env", "FLOTILLA_RANK=1"};
        for (const char* name : {"FLOTILLA_GROUP_STORE", "FLOTILLA_GROUP_BIND"}) {
          ASSERT_TRUE(env.count(name)) << "the learner's container sets no " << name;
          ranked.push_back(std::string(name) + "=" + env[name]);
        }
        ranked.insert(ranked.end(), argv.begin(), argv.end());
        ranked.insert(ranked.end(), {"--learner-replicas", "2"});
        auto [rcode, rout] = DryRun(ranked);
        EXPECT_EQ(rcode, 0) << rout;
        EXPECT_NE(rout.find("as rank 1 of 2 (store flotilla-learner-0.flotilla-learner:29500)"),
                  std::string::npos)
            << rout;
      }
    }
  }
  EXPECT_EQ(containers, 2);
  EXPECT_EQ(kinds["learner"], "StatefulSet");
  EXPECT_EQ(kinds["actor"], "Deployment");
}

TEST(ManifestsTest, TheLearnerResumesFromItsVolumeAndActorsRequestOneCoreEach) {
  for (const YAML::Node& d : Manifests()) {
    const std::string kind = d["kind"].as<std::string>();
    if (kind == "StatefulSet") {
      EXPECT_EQ(d["spec"]["replicas"].as<int>(), 1);
      EXPECT_TRUE(d["spec"]["volumeClaimTemplates"].IsSequence());
      const YAML::Node c = d["spec"]["template"]["spec"]["containers"][0];
      bool resumes = false;
      for (const YAML::Node& a : c["command"])
        resumes |= a.as<std::string>() == "--resume-if-present";
      EXPECT_TRUE(resumes);
      EXPECT_EQ(d["spec"]["template"]["metadata"]["annotations"]["prometheus.io/scrape"]
                    .as<std::string>(),
                "true");
    }
    if (kind == "Deployment") {
      const YAML::Node c = d["spec"]["template"]["spec"]["containers"][0];
      EXPECT_EQ(c["resources"]["requests"]["cpu"].as<std::string>(), "1");
      EXPECT_TRUE(d["spec"]["template"]["spec"]["securityContext"]["runAsNonRoot"].as<bool>());
    }
    if (kind == "Service") {
      EXPECT_EQ(d["spec"]["clusterIP"].as<std::string>(), "None") << "headless: pod DNS names";
    }
  }
}

// The systemd template units' ExecStart lines, with their environment file, as systemd
// would run them.
TEST(ManifestsTest, TheSystemdUnitsStartRealBinariesWithFlagsTheyAccept) {
  testing::TempDir scratch;
  std::map<std::string, std::string> env;
  std::ifstream example(kSource + "/deploy/systemd/flotilla.env.example");
  for (std::string line; std::getline(example, line);) {
    if (line.empty() || line[0] == '#') continue;
    const size_t eq = line.find('=');
    ASSERT_NE(eq, std::string::npos) << line;
    env[line.substr(0, eq)] = line.substr(eq + 1);
  }
  for (const char* unit : {"flotilla-learner@.service", "flotilla-actor@.service"}) {
    std::ifstream in(kSource + "/deploy/systemd/" + unit);
    std::string line, exec;
    while (std::getline(in, line)) {
      if (line.rfind("ExecStart=", 0) == 0) exec = line.substr(10);
    }
    ASSERT_FALSE(exec.empty()) << unit;
    exec = std::regex_replace(exec, std::regex("%i"), "test");
    for (const auto& [name, value] : env) {
      exec = std::regex_replace(exec, std::regex("\\$\\{" + name + "\\}"), value);
    }
    std::vector<std::string> argv;
    std::istringstream words(exec);
    for (std::string w; words >> w;) argv.push_back(MapPath(w, scratch.path()));
    EXPECT_TRUE(std::filesystem::exists(argv[0])) << argv[0];
    auto [code, out] = DryRun(argv);
    EXPECT_EQ(code, 0) << unit << ": " << out;
    EXPECT_NE(out.find("would"), std::string::npos) << out;
  }
}

// systemd's own check of the units, in a root of their own that holds the binaries where
// the units expect them (/opt/flotilla/bin), the system's unit files and an env file.
TEST(ManifestsTest, SystemdAnalyzeVerifiesTheUnits) {
  const std::string analyze = "/usr/bin/systemd-analyze";
  if (!std::filesystem::exists(analyze)) GTEST_SKIP() << "systemd-analyze is not installed";
  testing::TempDir root;
  namespace fs = std::filesystem;
  const std::string r = root.path();
  fs::create_directories(r + "/opt/flotilla/bin");
  fs::create_directories(r + "/etc/systemd/system");
  fs::create_directories(r + "/etc/flotilla");
  fs::create_directories(r + "/usr/lib/systemd");
  // Symlinks kept as they are (masked units point at /dev/null).
  fs::copy("/usr/lib/systemd/system", r + "/usr/lib/systemd/system",
           fs::copy_options::recursive | fs::copy_options::copy_symlinks);
  for (const char* bin : {"flotilla-learner", "flotilla-actor"}) {
    fs::copy_file(kBinary + "/bin/" + bin, r + "/opt/flotilla/bin/" + bin);
  }
  std::vector<std::string> argv = {analyze, "verify", "--man=no", "--root=" + r};
  for (const char* unit : {"flotilla-learner", "flotilla-actor"}) {
    fs::copy_file(kSource + "/deploy/systemd/" + unit + "@.service",
                  r + "/etc/systemd/system/" + unit + "@.service");
    argv.push_back(std::string(unit) + "@test.service");
  }
  fs::copy_file(kSource + "/deploy/systemd/flotilla.env.example", r + "/etc/flotilla/test.env");
  std::string cmd;
  for (const std::string& a : argv) cmd += "'" + a + "' ";
  auto p = Subprocess::Spawn({"/bin/sh", "-c", cmd + "2>&1"}, true);
  ASSERT_TRUE(p.ok());
  const std::string out = p.value().ReadAll();
  EXPECT_EQ(p.value().Wait(), 0) << out;
  EXPECT_EQ(out, "") << "systemd-analyze verify found: " << out;
}

TEST(ManifestsTest, TheConfigMapsDdsConfigurationFindsTheLearnerByItsServiceName) {
  const std::string why = tools::NetnsHosts::Unavailable();
  if (!why.empty()) GTEST_SKIP() << why;
  testing::TempDir dir;
  auto cluster = tools::NetnsHosts::Create(2, dir.path());
  ASSERT_TRUE(cluster.ok()) << cluster.status().message();
  ASSERT_TRUE(cluster.value()->AddHostName("flotilla-learner-0.flotilla-learner", 1).ok());
  const std::string xml = dir.path() + "/configmap.xml";
  std::ofstream(xml) << ConfigMapData(Manifests()).at("cyclonedds.xml");
  const std::string exp = testing::WriteExperiment(dir, "paper_2usv.textproto",
                                                   "envs: 8 exploration { warmup_steps: 3000 }");
  const std::string run = testing::UniqueRun("configmap");
  auto learner = cluster.value()->Spawn(1,
                                        {kBinary + "/bin/flotilla-learner", "--config", exp,
                                         "--run", run, "--run-dir", dir.path() + "/run", "--json"},
                                        true, "file://" + xml);
  ASSERT_TRUE(learner.ok()) << learner.status().message();
  // The actor may start before the learner is up: it must still find it (SPDPInterval).
  auto actor = cluster.value()->Spawn(
      2, {testing::ActorBinary(), "--config", exp, "--run", run, "--actor-id-from-host", "--json"},
      true, "file://" + xml);
  ASSERT_TRUE(actor.ok()) << actor.status().message();
  bool arriving = false;
  for (int i = 0; i < 150 && !arriving; ++i) {
    auto l = learner.value().ReadLine(std::chrono::milliseconds(200));
    arriving = l && testing::JsonField(*l, "transitions") > 0;
  }
  ASSERT_TRUE(arriving) << "no transition reached the learner within 30 s";
  actor.value().Signal(SIGTERM);
  const std::string out = actor.value().ReadAll();
  ASSERT_EQ(actor.value().Wait(), 0) << out;
  const double sent = testing::JsonField(out.substr(out.rfind('{')), "transitions_sent");
  EXPECT_GT(sent, 0);
  bool received = false;
  for (int i = 0; i < 100 && !received; ++i) {
    auto l = learner.value().ReadLine(std::chrono::milliseconds(200));
    received = l && testing::JsonField(*l, "transitions") == sent;
  }
  EXPECT_TRUE(received) << "the learner never counted the actor's " << sent << " transitions";
  learner.value().Signal(SIGTERM);
  learner.value().ReadAll();
  EXPECT_EQ(learner.value().Wait(), 0);
}

}  // namespace
}  // namespace flotilla
