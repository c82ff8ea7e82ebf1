#include "shared/core/atomic_file.h"

#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

namespace longmap::core {
namespace {

class AtomicFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("longmap_atomic_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  size_t FileCount() const {
    return std::distance(std::filesystem::directory_iterator(dir_),
                         std::filesystem::directory_iterator());
  }
  std::filesystem::path dir_;
};

TEST_F(AtomicFileTest, WritesAndReplaces) {
  const std::string path = dir_ / "a.txt";
  ASSERT_TRUE(WriteFileAtomically(path, "first").ok());
  EXPECT_EQ(ReadFileToString(path).value(), "first");
  ASSERT_TRUE(WriteFileAtomically(path, "second").ok());
  EXPECT_EQ(ReadFileToString(path).value(), "second");
  EXPECT_EQ(FileCount(), 1u);  // no temporary left behind
}

TEST_F(AtomicFileTest, AbandonedWriteLeavesTheOldFile) {
  const std::string path = dir_ / "a.txt";
  ASSERT_TRUE(WriteFileAtomically(path, "old").ok());
  {
    auto writer = AtomicFileWriter::Open(path);
    ASSERT_TRUE(writer.ok());
    ASSERT_TRUE(writer->Write("half of the new").ok());
  }  // destroyed without Commit
  EXPECT_EQ(ReadFileToString(path).value(), "old");
  EXPECT_EQ(FileCount(), 1u);
}

TEST_F(AtomicFileTest, ProcessKilledMidWriteLeavesTheOldFile) {
  const std::string path = dir_ / "a.txt";
  ASSERT_TRUE(WriteFileAtomically(path, "old").ok());
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    auto writer = AtomicFileWriter::Open(path);
    if (!writer.ok()) _exit(2);
    (void)writer->Write("partial");
    _exit(0);  // dies before Commit, with no destructors: the crash case
  }
  int status = 0;
  waitpid(pid, &status, 0);
  EXPECT_EQ(ReadFileToString(path).value(), "old");
}

TEST_F(AtomicFileTest, StaleTemporariesOfDeadWritersAreRemovedAndLiveOnesKept) {
  const std::string path = dir_ / "a.txt";
  ASSERT_TRUE(WriteFileAtomically(path, "old").ok());
  // A writer that died mid-write leaves its temporary (no destructor ran).
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    auto writer = AtomicFileWriter::Open(path);
    if (!writer.ok()) _exit(2);
    (void)writer->Write("partial");
    _exit(0);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  std::string dead_temp;  // "<path>.tmp.<pid>.<n>", n from the counter the child inherited
  for (const auto& entry : std::filesystem::directory_iterator(dir_)) {
    if (entry.path().string().rfind(path + ".tmp." + std::to_string(pid) + ".", 0) == 0) {
      dead_temp = entry.path().string();
    }
  }
  ASSERT_FALSE(dead_temp.empty()) << "the dead writer left no temporary";
  // The temporary of a live writer of another process (the parent of this test is alive), and
  // files that only look alike, stay.
  const std::string live_temp = path + ".tmp." + std::to_string(getppid()) + ".3";
  const std::string other = path + ".tmp.notes";
  const std::string other_target = (dir_ / "b.txt").string() + ".tmp." + std::to_string(pid) + ".0";
  for (const std::string& p : {live_temp, other, other_target}) std::ofstream(p) << "x";

  const Expected<int> removed = RemoveStaleTemporaries(path);
  ASSERT_TRUE(removed.ok()) << removed.status().ToString();
  EXPECT_EQ(*removed, 1);
  EXPECT_FALSE(std::filesystem::exists(dead_temp));
  for (const std::string& p : {live_temp, other, other_target}) {
    EXPECT_TRUE(std::filesystem::exists(p)) << p;
  }
  EXPECT_EQ(ReadFileToString(path).value(), "old");
  EXPECT_EQ(RemoveStaleTemporaries((dir_ / "missing_dir" / "a.txt").string()).value(), 0);
}

TEST_F(AtomicFileTest, ErrorsNameThePath) {
  const std::string path = dir_ / "missing_dir" / "a.txt";
  const Status s = WriteFileAtomically(path, "x");
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kIoError);
  EXPECT_NE(s.message().find(path), std::string::npos);
  const auto r = ReadFileToString(path);
  EXPECT_EQ(r.status().code(), StatusCode::kNotFound);
}

}  // namespace
}  // namespace longmap::core
