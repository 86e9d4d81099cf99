#include "common/atomic_file.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <vector>

#include "tests/support/dds_test_support.h"

namespace flotilla {
namespace {

std::string Contents(const std::string& path) {
  std::stringstream s;
  s << std::ifstream(path, std::ios::binary).rdbuf();
  return s.str();
}

TEST(AtomicFileTest, AnAtomicWriteReplacesTheFileAndLeavesNoTemporaryBehind) {
  testing::TempDir dir;
  const std::string path = dir.path() + "/x.bin";
  ASSERT_TRUE(WriteFileAtomically(path, "first").ok());
  ASSERT_TRUE(WriteFileAtomically(path, "second").ok());
  EXPECT_EQ(Contents(path), "second");
  EXPECT_FALSE(std::ifstream(path + ".tmp").good());
  const Status bad = WriteFileAtomically("/no/such/dir/x.bin", "x");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("/no/such/dir/x.bin.tmp"), std::string::npos) << bad.message();
}

TEST(AtomicFileTest, AnUncommittedWriteLeavesThePreviousFileIntact) {
  testing::TempDir dir;
  const std::string path = dir.path() + "/x.bin";
  ASSERT_TRUE(WriteFileAtomically(path, "previous").ok());
  {
    AtomicFile f(path);
    f.Write("half of a new", 13);
  }  // as if the process died before Commit()
  EXPECT_EQ(Contents(path), "previous");
  EXPECT_FALSE(std::ifstream(path + ".tmp").good());
}

TEST(AtomicFileTest, TheDigestDoesNotDependOnHowWritesWereSplit) {
  testing::TempDir dir;
  // Over two chunks, written in odd pieces, against one write and the file on disk.
  std::vector<char> data(AtomicFile::kChunk * 2 + 12345);
  for (size_t i = 0; i < data.size(); ++i) data[i] = static_cast<char>(i * 7 + (i >> 9));
  AtomicFile pieces(dir.path() + "/a");
  for (size_t at = 0; at < data.size();) {
    const size_t n = std::min<size_t>(data.size() - at, 1 + (at % 70001));
    pieces.Write(data.data() + at, n);
    at += n;
  }
  ASSERT_TRUE(pieces.Commit().ok());
  AtomicFile whole(dir.path() + "/b");
  whole.Write(data.data(), data.size());
  ASSERT_TRUE(whole.Commit().ok());
  Result<FileDigest> on_disk = DigestFile(dir.path() + "/a");
  ASSERT_TRUE(on_disk.ok()) << on_disk.status().message();
  EXPECT_EQ(pieces.digest().bytes, data.size());
  EXPECT_EQ(on_disk.value().bytes, data.size());
  EXPECT_EQ(pieces.digest().checksum, whole.digest().checksum);
  EXPECT_EQ(pieces.digest().checksum, on_disk.value().checksum);

  data[AtomicFile::kChunk + 3] ^= 1;  // one flipped bit is seen
  ASSERT_TRUE(WriteFileAtomically(dir.path() + "/c", std::string(data.begin(), data.end())).ok());
  EXPECT_NE(DigestFile(dir.path() + "/c").value().checksum, on_disk.value().checksum);
  EXPECT_FALSE(DigestFile(dir.path() + "/missing").ok());
}

}  // namespace
}  // namespace flotilla
