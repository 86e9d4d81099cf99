#include "learner/checkpoint.h"

#include <google/protobuf/text_format.h>
#include <google/protobuf/util/message_differencer.h>
#include <sys/stat.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "common/atomic_file.h"
#include "common/textproto.h"
#include "idl/checkpoint.pb.h"
#include "idl/experiment.pb.h"
#include "idl/options.pb.h"
#include "idl/scenario.pb.h"

namespace flotilla::learner {
namespace {

constexpr uint32_t kFormat = 1;

void Describe(const std::string& name, const FileDigest& d, proto::CheckpointFile* f) {
  f->set_name(name);
  f->set_bytes(d.bytes);
  f->set_checksum(d.checksum);
}

// A checkpoint file whose size and checksum match the manifest's, or an error naming it.
Result<std::string> VerifiedPath(const std::string& dir, const proto::CheckpointFile& f,
                                 const std::string& manifest) {
  if (f.name().empty() || f.name().find('/') != std::string::npos) {
    return Status::BadInput(manifest + ": a file entry has no usable name (corrupt manifest?)");
  }
  const std::string path = dir + "/" + f.name();
  Result<FileDigest> d = DigestFile(path);
  if (!d.ok()) return Status::BadInput(d.status().message() + " (named by " + manifest + ")");
  if (d.value().bytes != f.bytes()) {
    return Status::BadInput(path + ": " + std::to_string(d.value().bytes) +
                            " bytes, the manifest says " + std::to_string(f.bytes()) +
                            " (truncated or overwritten)");
  }
  if (d.value().checksum != f.checksum()) {
    return Status::BadInput(path + ": checksum differs from the manifest's (corrupt file)");
  }
  return path;
}

// Tells the differencer to skip every field the schema marks resume_may_change, in `d` and
// the messages nested in it.
void IgnoreResumeMayChange(const google::protobuf::Descriptor* d,
                           google::protobuf::util::MessageDifferencer* diff,
                           std::set<const google::protobuf::Descriptor*>* seen) {
  if (d == nullptr || !seen->insert(d).second) return;
  for (int i = 0; i < d->field_count(); ++i) {
    const google::protobuf::FieldDescriptor* f = d->field(i);
    if (f->options().GetExtension(proto::resume_may_change)) {
      diff->IgnoreField(f);
    } else {
      IgnoreResumeMayChange(f->message_type(), diff, seen);
    }
  }
}

// The first difference between two messages of one type, as `modified: field: a -> b`.
std::string FirstDifference(const google::protobuf::Message& was,
                            const google::protobuf::Message& now) {
  using google::protobuf::util::MessageDifferencer;
  std::string report;
  bool same = false;
  {
    MessageDifferencer diff;  // its report is complete once it is gone
    // Unset fields count as their defaults: writing a default out changes nothing.
    diff.set_message_field_comparison(MessageDifferencer::EQUIVALENT);
    std::set<const google::protobuf::Descriptor*> seen;
    IgnoreResumeMayChange(was.GetDescriptor(), &diff, &seen);
    diff.ReportDifferencesToString(&report);
    same = diff.Compare(was, now);
  }
  if (same) return "";
  std::stringstream lines(report);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("ignored:", 0) != 0) return line;
  }
  return "a difference the report does not show";
}

}  // namespace

void RunCounters::SaveTo(proto::CheckpointManifest* manifest) const {
  manifest->set_updates(updates);
  manifest->set_policy_version(policy_version);
  manifest->set_transitions_received(transitions_received);
  manifest->set_training_s(training_s);
}

void RunCounters::RestoreFrom(const proto::CheckpointManifest& manifest) {
  updates = manifest.updates();
  policy_version = manifest.policy_version();
  transitions_received = manifest.transitions_received();
  training_s = manifest.training_s();
}

void IngestState::SaveTo(proto::CheckpointManifest* manifest) const {
  for (const dds::ActorRecord& r : ledger) {
    proto::IngestLife* l = manifest->add_ingest();
    l->set_actor_id(r.actor_id);
    l->set_incarnation(r.incarnation);
    l->set_batches(r.batches);
    l->set_transitions(r.transitions);
    l->set_next_sequence(r.next_sequence);
    l->set_gaps(r.gaps);
    l->set_policy_version(r.policy_version);
    for (uint64_t m : r.missing) l->add_missing(m);
  }
  if (!journal.empty()) manifest->set_journal(journal);
}

void IngestState::RestoreFrom(const proto::CheckpointManifest& manifest) {
  ledger.clear();
  for (const proto::IngestLife& l : manifest.ingest()) {
    dds::ActorRecord r;
    r.actor_id = l.actor_id();
    r.incarnation = l.incarnation();
    r.batches = l.batches();
    r.transitions = l.transitions();
    r.next_sequence = l.next_sequence();
    r.gaps = l.gaps();
    r.policy_version = l.policy_version();
    r.missing.insert(l.missing().begin(), l.missing().end());
    ledger.push_back(std::move(r));
  }
  journal = manifest.journal();
}

Checkpointer::Checkpointer(std::string dir, const ExperimentConfig& experiment,
                           const sim::ScenarioConfig& scenario)
    : dir_(std::move(dir)), experiment_text_(experiment.text), scenario_text_(scenario.text) {}

bool Checkpointer::Exists() const {
  struct stat st {};
  return stat(manifest_path().c_str(), &st) == 0;
}

Status Checkpointer::Write(const CheckpointParts& parts) {
  if (mkdir(dir_.c_str(), 0755) != 0 && errno != EEXIST) {
    return Status::Io(dir_ + ": cannot create checkpoint folder: " + std::strerror(errno));
  }
  // Names unique to this write, so the files the current manifest names are never touched.
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(
                      std::chrono::system_clock::now().time_since_epoch())
                      .count();
  const std::string stem = std::to_string(parts.run->updates) + "-" + std::to_string(ms);
  proto::CheckpointManifest m;
  m.set_format(kFormat);
  parts.run->SaveTo(&m);
  if (parts.replay != nullptr) parts.limiter->SaveTo(&m);
  if (parts.replay != nullptr && parts.ingest != nullptr) parts.ingest->SaveTo(&m);
  char when[32];
  const std::time_t now = std::time(nullptr);
  std::strftime(when, sizeof(when), "%Y-%m-%d %H:%M:%S", std::localtime(&now));
  m.set_written_at(when);
  m.set_experiment(experiment_text_);
  m.set_scenario(scenario_text_);

  const std::string trainer_name = "trainer-" + stem + ".pt";
  FileDigest trainer_digest;
  if (Status s = parts.trainer->Save(dir_ + "/" + trainer_name, &trainer_digest); !s.ok()) {
    return s;
  }
  Describe(trainer_name, trainer_digest, m.mutable_trainer());
  if (parts.replay != nullptr) {
    const std::string replay_name = "replay-" + stem + ".bin";
    FileDigest replay_digest;
    if (Status s = parts.replay->Save(dir_ + "/" + replay_name, &replay_digest); !s.ok()) {
      return s;
    }
    Describe(replay_name, replay_digest, m.mutable_replay());
  }
  std::string text;
  google::protobuf::TextFormat::PrintToString(m, &text);
  const std::string header =
      "# Learner checkpoint (schema: idl/checkpoint.proto). Resume with\n"
      "# flotilla-learner --resume --run-dir RUN_DIR --config FILE ...\n";
  if (Status s = WriteFileAtomically(manifest_path(), header + text); !s.ok()) return s;

  // The new checkpoint is complete: the previous one's files can go.
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir_, ec)) {
    const std::string name = entry.path().filename().string();
    const bool ours = name.rfind("trainer-", 0) == 0 || name.rfind("replay-", 0) == 0 ||
                      name.rfind("journal-", 0) == 0;
    if (ours && name != m.trainer().name() && name != m.replay().name() && name != m.journal()) {
      std::filesystem::remove(entry.path(), ec);
    }
  }
  return Status::Ok();
}

Status Checkpointer::CheckConfiguration(const std::string& experiment,
                                        const std::string& scenario) const {
  proto::Experiment was_e, now_e;
  proto::Scenario was_s, now_s;
  const std::string& m = manifest_path();
  if (!TextProtoFile().ParseText(experiment, m, &was_e).ok() ||
      !TextProtoFile().ParseText(scenario, m, &was_s).ok() ||
      !TextProtoFile().ParseText(experiment_text_, m, &now_e).ok() ||
      !TextProtoFile().ParseText(scenario_text_, m, &now_s).ok()) {
    return Status::BadInput(manifest_path() + ": its experiment or scenario does not parse");
  }
  if (std::string d = FirstDifference(was_e, now_e); !d.empty()) {
    return Status::BadInput(
        manifest_path() +
        ": the experiment differs from the checkpoint's (checkpoint -> --config): " + d);
  }
  if (std::string d = FirstDifference(was_s, now_s); !d.empty()) {
    return Status::BadInput(
        manifest_path() +
        ": the scenario differs from the checkpoint's (checkpoint -> --config): " + d);
  }
  return Status::Ok();
}

namespace {

Result<proto::CheckpointManifest> ReadManifest(const std::string& manifest) {
  std::ifstream in(manifest);
  if (!in) {
    return Status::BadInput(manifest +
                            ": no checkpoint there (missing; was the run ever "
                            "checkpointed?)");
  }
  std::stringstream text;
  text << in.rdbuf();
  proto::CheckpointManifest m;
  // A parser that reports, not logs: the one error line names the file and the place.
  if (Status s = TextProtoFile().ParseText(text.str(), manifest, &m); !s.ok()) {
    return Status::BadInput(s.message() + " (not a checkpoint manifest: corrupt or truncated?)");
  }
  if (m.format() != kFormat || !m.has_trainer() || !m.has_updates()) {
    return Status::BadInput(manifest + ": format " + std::to_string(m.format()) +
                            " or missing fields; this build reads format " +
                            std::to_string(kFormat));
  }
  return m;
}

}  // namespace

Result<std::string> Checkpointer::TrainerFile(const std::string& dir) {
  const std::string manifest = dir + "/manifest.textproto";
  Result<proto::CheckpointManifest> m = ReadManifest(manifest);
  if (!m.ok()) return m.status();
  return VerifiedPath(dir, m.value().trainer(), manifest);
}

Result<bool> Checkpointer::Restore(const CheckpointParts& parts) const {
  const std::string manifest = manifest_path();
  Result<proto::CheckpointManifest> read = ReadManifest(manifest);
  if (!read.ok()) return read.status();
  const proto::CheckpointManifest& m = read.value();
  if (Status s = CheckConfiguration(m.experiment(), m.scenario()); !s.ok()) return s;
  Result<std::string> trainer_path = VerifiedPath(dir_, m.trainer(), manifest);
  if (!trainer_path.ok()) return trainer_path.status();
  std::string replay_path;
  if (m.has_replay() && parts.replay != nullptr) {
    Result<std::string> p = VerifiedPath(dir_, m.replay(), manifest);
    if (!p.ok()) return p.status();
    replay_path = p.value();
  }
  if (Status s = parts.trainer->Restore(trainer_path.value()); !s.ok()) return s;
  parts.run->RestoreFrom(m);
  if (replay_path.empty()) return false;
  if (Status s = parts.replay->Restore(replay_path); !s.ok()) return s;
  parts.limiter->RestoreFrom(m);
  if (parts.ingest != nullptr) parts.ingest->RestoreFrom(m);
  return true;
}

}  // namespace flotilla::learner
