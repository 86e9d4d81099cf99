#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "common/checksum.h"
#include "common/status.h"

namespace flotilla {

// Size and content checksum of a file, as a checkpoint manifest records them.
struct FileDigest {
  uint64_t bytes = 0;
  uint64_t checksum = 0;
};

// A file written in pieces and published in one step: writes go to `path.tmp`, Commit()
// fsyncs and renames it over `path`, so a crash mid-write leaves the previous file intact.
// An uncommitted file is removed on destruction. The first failure sticks and is reported
// by Commit(), naming the file and the failing step.
class AtomicFile {
 public:
  explicit AtomicFile(std::string path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  // Buffered; the checksum runs over whole kChunk blocks, as DigestFile() reads them, so
  // the digest does not depend on how the writes were split.
  void Write(const void* data, size_t n);
  template <typename T>
  void WriteValue(const T& v) {
    Write(&v, sizeof(T));
  }
  Status Commit();
  // What has been written so far (valid after Commit too).
  FileDigest digest() const { return {bytes_, sum_.value()}; }

  static constexpr size_t kChunk = 1 << 20;

 private:
  void Flush();

  std::string path_, tmp_;
  int fd_ = -1;
  bool committed_ = false;
  std::string error_;
  uint64_t bytes_ = 0;
  Checksum sum_;
  std::string buffer_;
};

// Writes bytes to `path` atomically (temporary + fsync + rename).
Status WriteFileAtomically(const std::string& path, const std::string& bytes);

// Reads a whole file's size and checksum; errors name the file.
Result<FileDigest> DigestFile(const std::string& path);

}  // namespace flotilla
