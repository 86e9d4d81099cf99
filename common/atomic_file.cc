#include "common/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <vector>

namespace flotilla {

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)), tmp_(path_ + ".tmp") {
  fd_ = open(tmp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) error_ = tmp_ + ": cannot create: " + std::strerror(errno);
}

AtomicFile::~AtomicFile() {
  if (fd_ >= 0) close(fd_);
  if (!committed_) unlink(tmp_.c_str());
}

void AtomicFile::Write(const void* data, size_t n) {
  const char* p = static_cast<const char*>(data);
  bytes_ += n;
  while (n > 0) {
    const size_t take = std::min(n, kChunk - buffer_.size());
    buffer_.append(p, take);
    p += take;
    n -= take;
    if (buffer_.size() == kChunk) Flush();
  }
}

void AtomicFile::Flush() {
  sum_.Add(buffer_.data(), buffer_.size());
  const char* p = buffer_.data();
  size_t n = error_.empty() ? buffer_.size() : 0;
  while (n > 0) {
    const ssize_t w = write(fd_, p, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) {
      error_ = tmp_ + ": write failed: " + std::strerror(errno);
      break;
    }
    p += w;
    n -= static_cast<size_t>(w);
  }
  buffer_.clear();
}

Status AtomicFile::Commit() {
  Flush();
  if (error_.empty() && fsync(fd_) != 0) error_ = tmp_ + ": fsync failed: " + std::strerror(errno);
  if (fd_ >= 0 && close(fd_) != 0 && error_.empty()) {
    error_ = tmp_ + ": close failed: " + std::strerror(errno);
  }
  fd_ = -1;
  if (!error_.empty()) return Status::Io(error_);
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0) {
    return Status::Io(path_ + ": rename failed: " + std::strerror(errno));
  }
  committed_ = true;
  return Status::Ok();
}

Status WriteFileAtomically(const std::string& path, const std::string& bytes) {
  AtomicFile f(path);
  f.Write(bytes.data(), bytes.size());
  return f.Commit();
}

Result<FileDigest> DigestFile(const std::string& path) {
  const int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return Status::Io(path + ": cannot open: " + std::strerror(errno));
  FileDigest d;
  Checksum sum;
  std::vector<char> buf(AtomicFile::kChunk);
  for (bool eof = false; !eof;) {
    // Whole chunks, as AtomicFile checksums them.
    size_t have = 0;
    while (have < buf.size()) {
      const ssize_t n = read(fd, buf.data() + have, buf.size() - have);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) {
        const std::string err = std::strerror(errno);
        close(fd);
        return Status::Io(path + ": read failed: " + err);
      }
      if (n == 0) {
        eof = true;
        break;
      }
      have += static_cast<size_t>(n);
    }
    sum.Add(buf.data(), have);
    d.bytes += have;
  }
  close(fd);
  d.checksum = sum.value();
  return d;
}

}  // namespace flotilla
