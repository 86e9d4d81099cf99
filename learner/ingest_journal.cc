#include "learner/ingest_journal.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <type_traits>
#include <vector>

#include "common/checksum.h"
#include "common/dds/transition_codec.h"

namespace flotilla::learner {
namespace {

constexpr uint32_t kMagic = 0x324A4C46;    // "FLJ2": records with next_obs_rows
constexpr uint32_t kMagicV1 = 0x314A4C46;  // "FLJ1": before next_obs elision

struct RecordHeader {
  uint32_t magic;
  uint32_t count;          // transitions
  uint64_t body_bytes;     // what follows the header
  uint64_t body_checksum;  // flotilla::Checksum of the body
};

// The batch's own fields, first in the body; its six arrays follow, in TransitionBatch order.
struct BatchFields {
  uint32_t actor_id;
  uint32_t num_envs;
  uint64_t actor_incarnation;
  uint64_t sequence_number;
  uint64_t unacked_from;
  uint64_t policy_version;
  uint64_t checksum;
  uint32_t first_env;
  uint32_t next_obs_rows;  // rows whose next_obs the record holds (the rest were elided)
};

struct ArraySizes {
  size_t obs, actions, rewards, next_obs, flags, next_obs_rows;  // elements per array
  size_t bytes() const {
    return sizeof(float) * (obs + actions + rewards + next_obs) + 2 * flags + next_obs_rows;
  }
};

// next_rows: rows whose next_obs is present; fewer than count means next_obs_rows is a
// bitmap of ceil(count / 8) bytes (TransitionBatch.next_obs_rows).
ArraySizes SizesFor(const EnvSpec& spec, uint32_t count, uint32_t next_rows) {
  const size_t n = size_t{count} * spec.num_agents;
  const size_t row = static_cast<size_t>(spec.num_agents) * static_cast<size_t>(spec.obs_dim);
  return {n * spec.obs_dim,
          n * spec.action_dim,
          n,
          next_rows * row,
          n,
          next_rows < count ? (size_t{count} + 7) / 8 : 0};
}

uint64_t BodyChecksum(const char* body, size_t n) {
  Checksum c;
  c.Add(body, n);
  return c.value();
}

std::string Errno(const std::string& path, const char* what) {
  return path + ": " + what + ": " + std::strerror(errno);
}

}  // namespace

Result<std::unique_ptr<IngestJournal>> IngestJournal::Open(const std::string& path,
                                                           const EnvSpec& spec) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) return Status::Io(Errno(path, "cannot open the ingest journal"));
  return std::unique_ptr<IngestJournal>(new IngestJournal(path, spec, fd));
}

IngestJournal::~IngestJournal() {
  if (fd_ >= 0) ::close(fd_);
}

Status IngestJournal::Append(const flotilla_msg_TransitionBatch& b) {
  const uint32_t next_rows =
      b.obs_dim > 0 && b.num_agents > 0 ? b.next_obs._length / (b.num_agents * b.obs_dim) : 0;
  const ArraySizes a = SizesFor(spec_, b.count, next_rows);
  const size_t body = sizeof(BatchFields) + a.bytes();
  buffer_.resize(sizeof(RecordHeader) + body);
  char* p = buffer_.data() + sizeof(RecordHeader);
  const BatchFields f{b.actor_id,        b.num_envs,     b.actor_incarnation,
                      b.sequence_number, b.unacked_from, b.policy_version,
                      b.checksum,        b.first_env,    next_rows};
  std::memcpy(p, &f, sizeof(f));
  p += sizeof(f);
  auto put = [&p](const void* src, size_t n) {
    if (n > 0) std::memcpy(p, src, n);
    p += n;
  };
  put(b.obs._buffer, sizeof(float) * a.obs);
  put(b.actions._buffer, sizeof(float) * a.actions);
  put(b.rewards._buffer, sizeof(float) * a.rewards);
  put(b.next_obs._buffer, sizeof(float) * a.next_obs);
  put(b.terminal._buffer, a.flags);
  put(b.truncated._buffer, a.flags);
  put(b.next_obs_rows._buffer, a.next_obs_rows);
  const RecordHeader h{kMagic, b.count, body,
                       BodyChecksum(buffer_.data() + sizeof(RecordHeader), body)};
  std::memcpy(buffer_.data(), &h, sizeof(h));
  size_t done = 0;
  while (done < buffer_.size()) {
    const ssize_t n = ::write(fd_, buffer_.data() + done, buffer_.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return Status::Io(Errno(path_, "cannot append to the ingest journal"));
    done += static_cast<size_t>(n);
  }
  return Status::Ok();
}

Result<JournalReplay> IngestJournal::Replay(
    const std::string& path, const std::string& run, const EnvSpec& spec,
    const std::function<void(const flotilla_msg_TransitionBatch&)>& fn) {
  JournalReplay out;
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    if (errno == ENOENT) return out;
    return Status::Io(Errno(path, "cannot read the ingest journal"));
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    ::close(fd);
    return Status::Io(Errno(path, "cannot stat the ingest journal"));
  }
  const uint64_t size = static_cast<uint64_t>(st.st_size);
  uint64_t offset = 0;
  std::vector<char> body;
  auto read_at = [fd](void* dst, size_t n, uint64_t at) {
    size_t done = 0;
    while (done < n) {
      const ssize_t r =
          ::pread(fd, static_cast<char*>(dst) + done, n - done, static_cast<off_t>(at + done));
      if (r < 0 && errno == EINTR) continue;
      if (r <= 0) return false;
      done += static_cast<size_t>(r);
    }
    return true;
  };
  // A limit on one record's size, so a damaged length cannot ask for gigabytes.
  const uint64_t max_body = sizeof(BatchFields) + SizesFor(spec, 1u << 20, 1u << 20).bytes();
  while (offset + sizeof(RecordHeader) <= size) {
    RecordHeader h;
    if (!read_at(&h, sizeof(h), offset)) break;
    if (offset == 0 && h.magic == kMagicV1) {
      ::close(fd);
      return Status::BadInput(path +
                              ": an ingest journal of an older build (before next_obs elision); "
                              "resume with that build, or start a new run");
    }
    if (h.magic != kMagic || h.body_bytes > max_body || offset + sizeof(h) + h.body_bytes > size ||
        h.body_bytes < sizeof(BatchFields)) {
      break;
    }
    body.resize(h.body_bytes);
    if (!read_at(body.data(), body.size(), offset + sizeof(h))) break;
    if (BodyChecksum(body.data(), body.size()) != h.body_checksum) break;
    BatchFields f;
    std::memcpy(&f, body.data(), sizeof(f));
    if (f.next_obs_rows > h.count) break;
    const ArraySizes a = SizesFor(spec, h.count, f.next_obs_rows);
    if (h.body_bytes != sizeof(BatchFields) + a.bytes()) break;
    flotilla_msg_TransitionBatch b;
    std::memset(&b, 0, sizeof(b));
    b.run = const_cast<char*>(run.c_str());
    b.actor_id = f.actor_id;
    b.actor_incarnation = f.actor_incarnation;
    b.sequence_number = f.sequence_number;
    b.unacked_from = f.unacked_from;
    b.policy_version = f.policy_version;
    b.num_agents = static_cast<uint32_t>(spec.num_agents);
    b.obs_dim = static_cast<uint32_t>(spec.obs_dim);
    b.action_dim = static_cast<uint32_t>(spec.action_dim);
    b.count = h.count;
    b.num_envs = f.num_envs;
    b.first_env = f.first_env;
    b.checksum = f.checksum;
    char* p = body.data() + sizeof(f);
    // Points each array of the batch into the body, in the order Append wrote them.
    auto take = [&p](auto* seq, size_t n) {
      using T = std::remove_pointer_t<decltype(seq->_buffer)>;
      seq->_buffer = reinterpret_cast<T*>(p);
      seq->_length = seq->_maximum = static_cast<uint32_t>(n);
      p += sizeof(T) * n;
    };
    take(&b.obs, a.obs);
    take(&b.actions, a.actions);
    take(&b.rewards, a.rewards);
    take(&b.next_obs, a.next_obs);
    take(&b.terminal, a.flags);
    take(&b.truncated, a.flags);
    take(&b.next_obs_rows, a.next_obs_rows);
    if (dds::ValidateBatch(b, run, spec)) break;
    fn(b);
    ++out.batches;
    out.transitions += h.count;
    offset += sizeof(h) + h.body_bytes;
  }
  ::close(fd);
  if (offset < size) {
    out.torn_bytes = size - offset;
    if (::truncate(path.c_str(), static_cast<off_t>(offset)) != 0) {
      return Status::Io(Errno(path, "cannot cut the torn tail of the ingest journal"));
    }
  }
  return out;
}

}  // namespace flotilla::learner
