#include "tools/chaos/soak_account.h"

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "common/experiment.h"
#include "common/textproto.h"
#include "idl/checkpoint.pb.h"

namespace flotilla::tools {
namespace {

using Key = std::pair<uint32_t, uint64_t>;

uint64_t U(const nlohmann::json& j, const char* field) {
  auto it = j.find(field);
  return it != j.end() && it->is_number_unsigned() ? it->get<uint64_t>() : 0;
}

// The learner's per-life counters from metrics.csv: the newest row of each incarnation.
Status SumLearnerLives(const std::string& path, SoakAccount* out) {
  std::ifstream in(path);
  std::string header;
  if (!std::getline(in, header)) return Status::BadInput(path + ": missing or empty");
  std::vector<std::string> names;
  std::istringstream h(header);
  for (std::string n; std::getline(h, n, ',');) names.push_back(n);
  auto column = [&names](const std::string& n) {
    for (size_t i = 0; i < names.size(); ++i) {
      if (names[i] == n) return static_cast<int>(i);
    }
    return -1;
  };
  const int inc = column("incarnation"), rej = column("rejected"), dup = column("duplicates");
  if (inc < 0 || rej < 0 || dup < 0) {
    return Status::BadInput(path + ": no incarnation, rejected or duplicates column");
  }
  std::map<std::string, std::pair<uint64_t, uint64_t>> lives;
  for (std::string row; std::getline(in, row);) {
    std::vector<std::string> cells;
    std::istringstream r(row);
    for (std::string c; std::getline(r, c, ',');) cells.push_back(c);
    if (cells.size() != names.size()) continue;
    lives[cells[inc]] = {std::stoull(cells[rej]), std::stoull(cells[dup])};
  }
  out->learner_lives += static_cast<int>(lives.size());
  for (const auto& [id, counts] : lives) {
    out->rejected += counts.first;
    out->duplicates += counts.second;
  }
  return Status::Ok();
}

// RUN_DIR, then the folders of ranks 1, 2, ... of a learner group as far as they exist.
std::vector<std::string> LearnerFolders(const std::string& run_dir) {
  std::vector<std::string> dirs{run_dir};
  for (int r = 1; std::filesystem::is_directory(RankRunDir(run_dir, r)); ++r) {
    dirs.push_back(RankRunDir(run_dir, r));
  }
  return dirs;
}

}  // namespace

Result<SoakAccount> AccountSoak(const std::string& run_dir) {
  std::map<Key, LifeAccount> lives;
  std::error_code ec;
  int logs = 0;
  for (const auto& entry : std::filesystem::directory_iterator(run_dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("actor-", 0) != 0 || entry.path().extension() != ".log") continue;
    ++logs;
    std::ifstream in(entry.path());
    for (std::string line; std::getline(in, line);) {
      const nlohmann::json j = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
      if (!j.is_object() || !j.contains("actor_incarnation")) continue;  // not a status line
      LifeAccount& l = lives[{static_cast<uint32_t>(U(j, "actor_id")), U(j, "actor_incarnation")}];
      l.actor_id = static_cast<uint32_t>(U(j, "actor_id"));
      l.incarnation = U(j, "actor_incarnation");
      l.sent = U(j, "transitions_sent");
      l.acked = U(j, "transitions_acked");
      l.queued = U(j, "transitions_queued");
      l.resent = U(j, "transitions_resent");
      l.dropped = U(j, "transitions_dropped");
      l.released = U(j, "transitions_released");
      l.clean_exit = j.value("stopping", false);
    }
  }
  if (ec) return Status::Io(run_dir + ": cannot list: " + ec.message());
  if (logs == 0)
    return Status::BadInput(run_dir + ": no actor-*.log (was it a flotilla train run?)");
  SoakAccount out;
  // Each rank of a learner group holds the shard of its actors in a folder of its own.
  for (const std::string& dir : LearnerFolders(run_dir)) {
    const std::string manifest = dir + "/checkpoint/manifest.textproto";
    proto::CheckpointManifest m;
    if (Status s = TextProtoFile().ParseFile(manifest, &m); !s.ok()) return s;
    for (const proto::IngestLife& life : m.ingest()) {
      LifeAccount& l = lives[{life.actor_id(), life.incarnation()}];
      l.actor_id = life.actor_id();
      l.incarnation = life.incarnation();
      l.in_learner += life.transitions();
      l.gaps += life.gaps();
      l.in_ledger = true;
    }
    if (Status st = SumLearnerLives(dir + "/metrics.csv", &out); !st.ok()) return st;
  }
  if (out.rejected > 0) {
    out.problems.push_back("the learner rejected " + std::to_string(out.rejected) +
                           " batches (validation)");
  }
  for (auto& [key, l] : lives) {
    const std::string who =
        "actor " + std::to_string(l.actor_id) + " life " + std::to_string(l.incarnation);
    out.acked += l.acked;
    out.in_learner += l.in_learner;
    if (l.clean_exit) {
      out.unacked_at_end += l.unacked();
    } else {
      ++out.killed_lives;
      out.unacked_at_kills += l.unacked();
    }
    if (l.in_learner < l.acked) {
      out.problems.push_back(who + ": " + std::to_string(l.acked) +
                             " transitions acknowledged, the learner holds " +
                             std::to_string(l.in_learner));
    }
    if (l.clean_exit && l.gaps > 0) {
      out.problems.push_back(who + ": " + std::to_string(l.gaps) +
                             " batches missing inside its stream, and it was never killed");
    }
    if (l.released > 0) {
      out.problems.push_back(who + ": let " + std::to_string(l.released) +
                             " unacknowledged transitions go (its memory cap)");
    }
    if (l.dropped > 0) {
      out.problems.push_back(who + ": dropped " + std::to_string(l.dropped) +
                             " transitions over its memory cap");
    }
    out.lives.push_back(l);
  }
  return out;
}

}  // namespace flotilla::tools
