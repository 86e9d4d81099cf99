// DDS Security with real processes on loopback: material from deploy/security/make-certs.sh,
// a secured learner and actor, and in this process the participants that must be kept out:
// one without credentials, one holding an actor's identity, and bad certificates.
#include <dds/dds.h>
#include <gtest/gtest.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/x509.h>
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "common/dds/domain.h"
#include "common/dds/security.h"
#include "common/dds/topics.h"
#include "common/dds/transition_codec.h"
#include "common/subprocess.h"
#include "idl/messages.h"
#include "sim/env_spec.h"
#include "sim/scenario.h"
#include "tests/support/dds_test_support.h"
#include "tests/support/json_process.h"

namespace flotilla {
namespace {

using json = nlohmann::json;
using std::chrono::seconds;
using testing::ActorIngest;
using testing::JsonProcess;
using testing::U;

// Runs deploy/security/make-certs.sh DIR; true on success.
bool MakeCerts(const std::string& dir) {
  auto p = Subprocess::Spawn(
      {"/bin/bash", std::string(FLOTILLA_SOURCE_DIR) + "/deploy/security/make-certs.sh", dir},
      true);
  if (!p.ok()) return false;
  p.value().ReadAll();
  return p.value().Wait() == 0;
}

// Re-issues DIR/actor.cert.pem with the same key and CA, valid only in the past (two days
// ago to yesterday): an expired certificate.
bool ExpireActorCertificate(const std::string& dir) {
  auto read = [](const std::string& path, auto fn) {
    FILE* f = std::fopen(path.c_str(), "r");
    if (f == nullptr) return decltype(fn(f))(nullptr);
    auto r = fn(f);
    std::fclose(f);
    return r;
  };
  X509* ca =
      read(dir + "/ca.pem", [](FILE* f) { return PEM_read_X509(f, nullptr, nullptr, nullptr); });
  X509* old = read(dir + "/actor.cert.pem",
                   [](FILE* f) { return PEM_read_X509(f, nullptr, nullptr, nullptr); });
  EVP_PKEY* ca_key = read(
      dir + "/ca.key", [](FILE* f) { return PEM_read_PrivateKey(f, nullptr, nullptr, nullptr); });
  bool ok = ca != nullptr && old != nullptr && ca_key != nullptr;
  X509* cert = ok ? X509_new() : nullptr;
  if (ok) {
    X509_set_version(cert, 2);
    ASN1_INTEGER_set(X509_get_serialNumber(cert), 4242);
    X509_set_subject_name(cert, X509_get_subject_name(old));
    X509_set_issuer_name(cert, X509_get_subject_name(ca));
    X509_set_pubkey(cert, X509_get0_pubkey(old));
    X509_gmtime_adj(X509_getm_notBefore(cert), -2 * 86400L);
    X509_gmtime_adj(X509_getm_notAfter(cert), -86400L);
    ok = X509_sign(cert, ca_key, EVP_sha256()) > 0;
    FILE* out = ok ? std::fopen((dir + "/actor.cert.pem").c_str(), "w") : nullptr;
    ok = out != nullptr && PEM_write_X509(out, cert) == 1;
    if (out != nullptr) std::fclose(out);
  }
  X509_free(cert);
  X509_free(ca);
  X509_free(old);
  EVP_PKEY_free(ca_key);
  return ok;
}

class SecurityTest : public ::testing::Test {
 protected:
  void SetUp() override {
    certs_ = dir_.path() + "/certs";
    ASSERT_TRUE(MakeCerts(certs_)) << "deploy/security/make-certs.sh failed";
    experiment_ = dir_.path() + "/experiment.textproto";
    std::ofstream(experiment_)
        << "name: \"secured\"\n"
        << "scenario_file: \"" << FLOTILLA_SOURCE_DIR << "/deploy/configs/paper_2usv.textproto\"\n"
        << "dds { security_dir: \"certs\" }\n"
        << "actor { envs: 16 max_env_steps_per_s: 4000 "
        << "exploration { warmup_steps: 1000 } }\n"
        << "policy { hidden: 32 hidden: 32 }\n"
        << "learner { min_size_to_sample: 1000 trainer { batch_size: 64 } "
        << "eval_every: 100000 publish_every: 10 checkpoint_every: 100000 }\n";
  }

  std::unique_ptr<JsonProcess> Start(std::vector<std::string> argv) {
    argv.insert(argv.end(),
                {"--config", experiment_, "--run", run_, "--domain", domain_, "--json"});
    auto p = Subprocess::Spawn(argv, true);
    EXPECT_TRUE(p.ok()) << p.status().message();
    return p.ok() ? std::make_unique<JsonProcess>(std::move(p).value()) : nullptr;
  }
  std::unique_ptr<JsonProcess> StartLearner() {
    return Start({std::string(FLOTILLA_BINARY_DIR) + "/bin/flotilla-learner", "--run-dir",
                  dir_.path() + "/run"});
  }
  std::unique_ptr<JsonProcess> StartActor(uint32_t id) {
    return Start({testing::ActorBinary(), "--actor-id", std::to_string(id)});
  }

  testing::TempDir dir_;
  std::string certs_, experiment_;
  const std::string run_ = testing::UniqueRun("secured");
  const std::string domain_ = std::to_string(testing::TestDomain());
};

TEST_F(SecurityTest, ASecuredRunTrainsAndDeliversEveryTransition) {
  auto learner = StartLearner();
  auto actor = StartActor(1);
  ASSERT_TRUE(learner && actor);
  ASSERT_TRUE(learner->WaitFor([](const json& l) { return U(l, "updates") >= 300; }, seconds(60)))
      << learner->last().dump();
  ASSERT_TRUE(actor->WaitFor([](const json& s) { return U(s, "policy_version") > 0; }, seconds(20)))
      << actor->last().dump();
  actor->Signal(SIGTERM);
  EXPECT_EQ(actor->Finish(), 0);
  const uint64_t sent = U(actor->last(), "transitions_sent");
  EXPECT_GT(sent, 0u);
  EXPECT_EQ(U(actor->last(), "transitions_queued"), 0u);
  EXPECT_TRUE(learner->WaitFor(
      [&](const json& l) { return U(ActorIngest(l, 1), "transitions") == sent; }, seconds(20)))
      << "actor sent " << sent << "; learner: " << learner->last().dump();
  EXPECT_EQ(U(learner->last(), "rejected"), 0u);
  EXPECT_EQ(U(learner->last(), "gaps"), 0u);
  learner->Signal(SIGTERM);
  EXPECT_EQ(learner->Finish(), 0);
}

TEST_F(SecurityTest, AParticipantWithoutCredentialsDiscoversNothingReadsNothingInjectsNothing) {
  auto learner = StartLearner();
  auto actor = StartActor(1);
  ASSERT_TRUE(learner && actor);
  auto plain = dds::Domain::Open(testing::TestDomain());
  ASSERT_TRUE(plain.ok()) << plain.status().message();
  auto weights = dds::OpenReader(plain.value(), run_, &flotilla_msg_PolicyWeights_desc,
                                 dds::kWeightsTopic, dds::WeightsQos());
  ASSERT_TRUE(weights.ok()) << weights.status().message();
  auto inject = dds::OpenWriter(plain.value(), run_, &flotilla_msg_TransitionBatch_desc,
                                dds::kTransitionsTopic, dds::TransitionQos(100));
  ASSERT_TRUE(inject.ok()) << inject.status().message();
  // DDS Security leaves participant announcements (SPDP) in the clear; what the protected
  // discovery hides is every topic, reader and writer of the secured ones.
  const dds_entity_t publications = dds_create_reader(
      plain.value().participant(), DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr);
  const dds_entity_t subscriptions = dds_create_reader(
      plain.value().participant(), DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, nullptr, nullptr);
  ASSERT_GT(publications, 0);
  ASSERT_GT(subscriptions, 0);

  // A well-formed batch of the run's shape from an actor id nobody uses: the learner would
  // take it from a participant it trusted.
  auto scenario =
      sim::LoadScenario(std::string(FLOTILLA_SOURCE_DIR) + "/deploy/configs/paper_2usv.textproto");
  ASSERT_TRUE(scenario.ok());
  const EnvSpec spec = sim::MakeEnvSpec(scenario.value());
  const uint32_t count = 8, k = static_cast<uint32_t>(spec.num_agents);
  const uint32_t obs = static_cast<uint32_t>(spec.obs_dim),
                 act = static_cast<uint32_t>(spec.action_dim);
  dds::OwnedBatch b;
  b.count = b.num_envs = count;
  b.policy_version = 1;
  b.obs.assign(count * k * obs, 0.1f);
  b.next_obs = b.obs;
  b.actions.assign(count * k * act, 0.0f);
  b.rewards.assign(count * k, 1.0f);
  b.terminal.assign(count * k, 0);
  b.truncated.assign(count * k, 0);
  b.Seal();
  flotilla_msg_TransitionBatch m;
  std::memset(&m, 0, sizeof(m));
  dds::ViewAsSample(b, &m);
  m.run = const_cast<char*>(run_.c_str());
  m.actor_id = 77;
  m.num_agents = k;
  m.obs_dim = obs;
  m.action_dim = act;

  // The secured pair trains and exchanges weights while the stranger writes.
  uint64_t seq = 0;
  ASSERT_TRUE(learner->WaitFor(
      [&](const json& l) {
        m.sequence_number = seq++;
        dds_write(inject.value().endpoint.get(), &m);
        return U(l, "updates") >= 300 && U(ActorIngest(l, 1), "transitions") > 0;
      },
      seconds(60)))
      << learner->last().dump();
  ASSERT_TRUE(actor->WaitFor([](const json& s) { return U(s, "policy_version") > 0; }, seconds(20)))
      << actor->last().dump();
  // Written samples reach nobody, and nothing arrived from the run's learner.
  EXPECT_GT(seq, 0u);
  EXPECT_TRUE(ActorIngest(learner->last(), 77).empty()) << learner->last().dump();
  EXPECT_EQ(U(learner->last(), "rejected"), 0u);
  dds_publication_matched_status_t pm{};
  dds_get_publication_matched_status(inject.value().endpoint.get(), &pm);
  EXPECT_EQ(pm.total_count, 0u);
  dds_subscription_matched_status_t sm{};
  dds_get_subscription_matched_status(weights.value().endpoint.get(), &sm);
  EXPECT_EQ(sm.total_count, 0u);
  int got = dds::TakeEach<flotilla_msg_PolicyWeights>(weights.value(), [](const auto&) {});
  EXPECT_EQ(got, 0);
  // The only readers and writers it knows of are its own.
  dds_guid_t self;
  ASSERT_EQ(dds_get_guid(plain.value().participant(), &self), DDS_RETCODE_OK);
  for (const dds_entity_t builtin : {publications, subscriptions}) {
    void* samples[64] = {};
    dds_sample_info_t infos[64];
    const int n = dds_read(builtin, samples, infos, 64, 64);
    for (int i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      const auto* e = static_cast<const dds_builtintopic_endpoint_t*>(samples[i]);
      EXPECT_EQ(std::memcmp(&e->participant_key, &self, sizeof(self)), 0)
          << "a participant without credentials discovered " << e->topic_name;
    }
    if (n > 0) dds_return_loan(builtin, samples, n);
  }
  learner->Signal(SIGTERM);
  actor->Signal(SIGTERM);
  EXPECT_EQ(actor->Finish(), 0);
  EXPECT_EQ(learner->Finish(), 0);
}

TEST_F(SecurityTest, AnActorIdentityMayNotPublishWeights) {
  auto learner = StartLearner();
  auto actor = StartActor(1);
  ASSERT_TRUE(learner && actor);
  ASSERT_TRUE(actor->WaitFor([](const json& s) { return U(s, "policy_version") > 0; }, seconds(60)))
      << actor->last().dump();
  const uint64_t incarnation = U(actor->last(), "learner_incarnation");
  auto id = dds::LoadSecurityIdentity(certs_, "actor");
  ASSERT_TRUE(id.ok()) << id.status().message();
  auto as_actor = dds::Domain::Open(testing::TestDomain(), "", &id.value());
  ASSERT_TRUE(as_actor.ok()) << as_actor.status().message();
  // Reading weights is an actor's right; writing them is refused by access control.
  auto reader = dds::OpenReader(as_actor.value(), run_, &flotilla_msg_PolicyWeights_desc,
                                dds::kWeightsTopic, dds::WeightsQos());
  EXPECT_TRUE(reader.ok()) << reader.status().message();
  auto writer = dds::OpenWriter(as_actor.value(), run_, &flotilla_msg_PolicyWeights_desc,
                                dds::kWeightsTopic, dds::WeightsQos());
  ASSERT_FALSE(writer.ok()) << "an actor identity created a PolicyWeights writer";
  EXPECT_NE(writer.status().message().find("Not Allowed By Security"), std::string::npos)
      << writer.status().message();
  // The actors keep running the learner's weights.
  ASSERT_TRUE(actor->WaitFor([](const json&) { return true; }, seconds(5)));
  EXPECT_EQ(U(actor->last(), "learner_incarnation"), incarnation);
  learner->Signal(SIGTERM);
  actor->Signal(SIGTERM);
  EXPECT_EQ(actor->Finish(), 0);
  EXPECT_EQ(learner->Finish(), 0);
}

TEST_F(SecurityTest, AnExpiredOrForeignCertificateIsRefusedNamingIt) {
  const std::string expired = dir_.path() + "/expired", foreign = dir_.path() + "/foreign";
  std::filesystem::copy(certs_, expired);
  ASSERT_TRUE(ExpireActorCertificate(expired));
  ASSERT_TRUE(MakeCerts(foreign));
  const std::string mixed = dir_.path() + "/mixed";
  std::filesystem::copy(certs_, mixed);
  for (const char* f : {"actor.cert.pem", "actor.key.pem"}) {
    std::filesystem::copy_file(foreign + "/" + f, mixed + "/" + f,
                               std::filesystem::copy_options::overwrite_existing);
  }
  const struct {
    std::string dir, says;
  } cases[] = {{expired, "certificate has expired"}, {mixed, "not signed by " + mixed + "/ca.pem"}};
  for (const auto& c : cases) {
    auto p = Subprocess::Spawn(
        {"/bin/sh", "-c",
         testing::ActorBinary() + " --config " + experiment_ + " --run x --actor-id 1 --domain " +
             domain_ + " --security-dir " + c.dir + " 2>&1"},
        true);
    ASSERT_TRUE(p.ok());
    const std::string out = p.value().ReadAll();
    EXPECT_EQ(p.value().Wait(), 2) << out;
    EXPECT_NE(out.find(c.dir + "/actor.cert.pem: " + c.says), std::string::npos) << out;
    EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
  }
}

}  // namespace
}  // namespace flotilla
