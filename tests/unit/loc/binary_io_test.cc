#include "shared/loc/binary_io.h"

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "shared/core/atomic_file.h"

namespace longmap::loc {
namespace {

constexpr char kMagic[9] = "LMTEST\0\0";

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("loc_binary_io_" + name)).string();
}

void WriteSample(const std::string& path) {
  auto writer = BinaryWriter::Open(path, kMagic, 3);
  ASSERT_TRUE(writer.ok()) << writer.status().ToString();
  ASSERT_TRUE(writer->Scalar<int32_t>(-7).ok());
  ASSERT_TRUE(writer->Array(std::vector<float>{1.5f, 2.5f, -3.0f}).ok());
  ASSERT_TRUE(writer->Commit().ok());
}

core::Status ReadSample(const std::string& path, std::vector<float>* values) {
  uint32_t version = 0;
  LONGMAP_ASSIGN_OR_RETURN(BinaryReader reader, BinaryReader::Open(path, kMagic, &version));
  EXPECT_EQ(version, 3u);
  int32_t scalar = 0;
  LONGMAP_RETURN_IF_ERROR(reader.Scalar("scalar", &scalar));
  EXPECT_EQ(scalar, -7);
  LONGMAP_RETURN_IF_ERROR(reader.Array("values", values));
  return reader.Finish();
}

TEST(BinaryIoTest, RoundTrips) {
  const std::string path = TempPath("roundtrip");
  WriteSample(path);
  std::vector<float> values;
  const core::Status status = ReadSample(path, &values);
  ASSERT_TRUE(status.ok()) << status.ToString();
  EXPECT_EQ(values, (std::vector<float>{1.5f, 2.5f, -3.0f}));
  std::filesystem::remove(path);
}

TEST(BinaryIoTest, RejectsFlippedByteTruncationAndWrongMagic) {
  const std::string path = TempPath("corrupt");
  WriteSample(path);
  auto contents = core::ReadFileToString(path);
  ASSERT_TRUE(contents.ok());
  std::vector<float> values;

  std::string flipped = *contents;
  flipped[8 + 4 + 4 + 8 + 1] ^= 0x10;  // inside the float array
  ASSERT_TRUE(core::WriteFileAtomically(path, flipped).ok());
  core::Status status = ReadSample(path, &values);
  EXPECT_EQ(status.code(), core::StatusCode::kCorrupt);
  EXPECT_NE(status.message().find("field 'checksum': stored checksum does not match"), std::string::npos)
      << status.message();

  ASSERT_TRUE(core::WriteFileAtomically(path, contents->substr(0, contents->size() - 10)).ok());
  status = ReadSample(path, &values);
  EXPECT_EQ(status.code(), core::StatusCode::kCorrupt);
  EXPECT_NE(status.message().find("field 'values'"), std::string::npos) << status.message();
  EXPECT_NE(status.message().find("truncated"), std::string::npos) << status.message();

  std::string wrong = *contents;
  wrong[0] = 'X';
  ASSERT_TRUE(core::WriteFileAtomically(path, wrong).ok());
  status = ReadSample(path, &values);
  EXPECT_EQ(status.code(), core::StatusCode::kParseError);
  EXPECT_NE(status.message().find("wrong magic"), std::string::npos) << status.message();

  ASSERT_TRUE(core::WriteFileAtomically(path, "LM").ok());
  status = ReadSample(path, &values);
  EXPECT_NE(status.message().find("too short"), std::string::npos) << status.message();
  std::filesystem::remove(path);
}

TEST(BinaryIoTest, RejectsAbsurdArrayLengthBeforeAllocating) {
  const std::string path = TempPath("length");
  {
    auto writer = BinaryWriter::Open(path, kMagic, 3);
    ASSERT_TRUE(writer.ok());
    ASSERT_TRUE(writer->Scalar<int32_t>(-7).ok());
    ASSERT_TRUE(writer->Scalar<uint64_t>(1ull << 60).ok());  // a count with no data behind it
    ASSERT_TRUE(writer->Commit().ok());
  }
  std::vector<float> values;
  const core::Status status = ReadSample(path, &values);
  EXPECT_EQ(status.code(), core::StatusCode::kCorrupt);
  EXPECT_NE(status.message().find("do not fit"), std::string::npos) << status.message();
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace longmap::loc
