// The binary container: an exact round trip with payloads aligned in the mapping, and every kind
// of damage (cut, flipped bit, forged count, other kind of file, other version) rejected with an
// error that names the file and the chunk or field; a writer that died leaves a temporary file
// that the next writer removes.

#include "shared/core/binary_container.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace longmap::core {
namespace {

constexpr ContainerFormat kFormat{"test", "LMTEST\0\0", 3};

class BinaryContainerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("longmap_container_test_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    path_ = (dir_ / "file.bin").string();
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // Three chunks: fields, an array of doubles, an empty one.
  void WriteSample() const {
    auto writer = ContainerWriter::Open(path_, kFormat);
    ASSERT_TRUE(writer.ok()) << writer.status().ToString();
    PayloadWriter fields;
    fields.Put<int32_t>(-7);
    fields.PutString("hello");
    fields.Put<uint8_t>(1);
    ASSERT_TRUE(writer->WriteChunk("fields", fields.bytes()).ok());
    ASSERT_TRUE(writer->WriteArray("values", values_).ok());
    ASSERT_TRUE(writer->WriteChunk("empty", {}).ok());
    ASSERT_TRUE(writer->Commit().ok());
  }
  std::string Bytes() const { return ReadFileToString(path_).value(); }
  void Write(const std::string& bytes) const {
    std::ofstream(path_, std::ios::binary | std::ios::trunc) << bytes;
  }
  // Reads everything WriteSample wrote; the first error.
  Status ReadSample() const {
    LONGMAP_ASSIGN_OR_RETURN(const ContainerReader reader, ContainerReader::Open(path_, kFormat));
    LONGMAP_ASSIGN_OR_RETURN(const size_t i, reader.Find("fields"));
    LONGMAP_ASSIGN_OR_RETURN(PayloadReader fields, reader.Fields(i));
    int32_t scalar = 0;
    std::string text;
    bool flag = false;
    LONGMAP_RETURN_IF_ERROR(fields.Get(&scalar, "scalar"));
    LONGMAP_RETURN_IF_ERROR(fields.GetString(&text, "text"));
    LONGMAP_RETURN_IF_ERROR(fields.GetFlag(&flag, "flag"));
    LONGMAP_RETURN_IF_ERROR(fields.Finish());
    LONGMAP_ASSIGN_OR_RETURN(const std::span<const double> values, reader.Array<double>("values", 5));
    LONGMAP_ASSIGN_OR_RETURN(const std::span<const uint8_t> empty, reader.Array<uint8_t>("empty", 0));
    EXPECT_EQ(scalar, -7);
    EXPECT_EQ(text, "hello");
    EXPECT_TRUE(flag);
    EXPECT_EQ(std::vector<double>(values.begin(), values.end()), values_);
    EXPECT_TRUE(empty.empty());
    return Status::Ok();
  }

  std::filesystem::path dir_;
  std::string path_;
  std::vector<double> values_ = {1.5, -2.25, 3e300, 0.0, 7.0};
};

TEST_F(BinaryContainerTest, RoundTripsWithAlignedPayloadsInTheMapping) {
  WriteSample();
  const Status status = ReadSample();
  ASSERT_TRUE(status.ok()) << status.ToString();
  auto reader = ContainerReader::Open(path_, kFormat);
  ASSERT_TRUE(reader.ok());
  ASSERT_EQ(reader->num_chunks(), 3u);
  EXPECT_EQ(reader->chunk(0).name, "fields");
  EXPECT_EQ(reader->chunk(1).name, "values");
  EXPECT_EQ(reader->chunk(2).name, "empty");
  EXPECT_TRUE(reader->VerifyAll().ok());
  for (size_t i = 0; i < reader->num_chunks(); ++i) {
    EXPECT_EQ(reader->chunk(i).payload_offset % kContainerAlignment, 0u);
    const auto payload = reader->Payload(i);
    ASSERT_TRUE(payload.ok());
    // In place: a view into the mapping, not a copy.
    EXPECT_EQ(payload->data(), reader->file()->data() + reader->chunk(i).payload_offset);
  }
  EXPECT_EQ(reinterpret_cast<uintptr_t>(reader->Array<double>("values", 5)->data()) % kContainerAlignment, 0u);
  // Header 16 B; 'fields' header at 32, payload [64, 78); 'values' header at 96, payload
  // [128, 168); 'empty' header at 224, payload at 256; 'end' header at 288, payload [320, 328).
  EXPECT_EQ(reader->chunk(1).header_offset, 96u);
  EXPECT_EQ(reader->chunk(2).header_offset, 224u);
  EXPECT_EQ(Bytes().size(), 328u);
}

TEST_F(BinaryContainerTest, EveryCutIsATruncatedFile) {
  WriteSample();
  const std::string bytes = Bytes();
  for (size_t cut = 0; cut < bytes.size(); ++cut) {
    Write(bytes.substr(0, cut));
    auto reader = ContainerReader::Open(path_, kFormat);
    ASSERT_FALSE(reader.ok()) << "cut at " << cut;
    EXPECT_EQ(reader.status().code(), StatusCode::kCorrupt) << reader.status().ToString();
    EXPECT_EQ(reader.status().message().rfind(path_ + ": ", 0), 0u) << reader.status().message();
    EXPECT_NE(reader.status().message().find("(truncated file)"), std::string::npos)
        << "cut at " << cut << ": " << reader.status().message();
  }
  Write(bytes.substr(0, 5));
  EXPECT_EQ(ContainerReader::Open(path_, kFormat).status().message(),
            path_ + ": 5 bytes, too short for a test file header (truncated file)");
  // Cut right after a chunk: only the missing end chunk tells.
  Write(bytes.substr(0, 168));
  EXPECT_EQ(ContainerReader::Open(path_, kFormat).status().message(),
            path_ + ": no end chunk after offset 168 (truncated file)");
}

TEST_F(BinaryContainerTest, EveryFlippedBitIsCaught) {
  WriteSample();
  const std::string bytes = Bytes();
  for (size_t at = 0; at < bytes.size(); ++at) {
    for (const int bit : {0, 5}) {
      std::string damaged = bytes;
      damaged[at] = static_cast<char>(damaged[at] ^ (1 << bit));
      Write(damaged);
      const Status status = ReadSample();
      ASSERT_FALSE(status.ok()) << "flip at " << at;
      EXPECT_EQ(status.message().rfind(path_ + ": ", 0), 0u) << status.message();
    }
  }
  // A flipped payload bit is named by its chunk's checksum.
  std::string damaged = bytes;
  damaged[130] ^= 0x01;  // inside 'values'
  Write(damaged);
  EXPECT_EQ(ReadSample().message(), path_ + ": chunk 'values' at offset 96: checksum mismatch (corrupt file)");
}

TEST_F(BinaryContainerTest, ForgedSizesAndCountsFailBeforeAnyAllocation) {
  // A 20-byte file: the header and 4 bytes that cannot hold a chunk.
  {
    WriteSample();
    Write(Bytes().substr(0, 16) + std::string("\x00\x00\x00\x01", 4));
    EXPECT_EQ(ContainerReader::Open(path_, kFormat).status().message(),
              path_ + ": 4 bytes at offset 16, too few for a chunk header (truncated file)");
  }
  // A chunk header claiming 2^40 payload bytes.
  {
    WriteSample();
    std::string bytes = Bytes();
    const uint64_t huge = uint64_t{1} << 40;
    std::memcpy(bytes.data() + 96 + 16, &huge, 8);
    Write(bytes);
    EXPECT_EQ(ContainerReader::Open(path_, kFormat).status().message(),
              path_ + ": chunk 'values' at offset 96: 1099511627776 bytes run past the end of the 328-byte "
                      "file (truncated file)");
  }
  // A well-formed chunk whose fields claim 2^40 elements.
  auto writer = ContainerWriter::Open(path_, kFormat);
  ASSERT_TRUE(writer.ok());
  PayloadWriter fields;
  fields.Put<uint64_t>(uint64_t{1} << 40);
  fields.Put<uint32_t>(uint32_t{1} << 31);
  ASSERT_TRUE(writer->WriteChunk("counts", fields.bytes()).ok());
  ASSERT_TRUE(writer->Commit().ok());
  auto reader = ContainerReader::Open(path_, kFormat);
  ASSERT_TRUE(reader.ok()) << reader.status().ToString();
  auto payload = reader->Fields(0);
  ASSERT_TRUE(payload.ok());
  uint64_t count = 0;
  EXPECT_EQ(payload->GetCount(&count, 8, "count").message(),
            path_ + ": chunk 'counts' at offset 32: field 'count': count 1099511627776 of items of at least 8 "
                    "bytes does not fit in the 4 bytes left in the chunk");
  std::string text;
  EXPECT_EQ(payload->GetString(&text, "name").message(),
            path_ + ": chunk 'counts' at offset 32: field 'name': needs 2147483648 bytes, 0 left in the chunk");
  EXPECT_EQ(reader->Array<double>("counts", uint64_t{1} << 40).status().message(),
            path_ + ": chunk 'counts' at offset 32: 12 bytes, expected 1099511627776 elements of 8 bytes");
}

TEST_F(BinaryContainerTest, OtherFilesVersionsAndLayoutsAreRejectedByName) {
  EXPECT_EQ(ContainerReader::Open(path_, kFormat).status().code(), StatusCode::kNotFound);
  WriteSample();
  const std::string good = Bytes();

  constexpr ContainerFormat kOther{"other", "LMOTHER\0", 3};
  auto other = ContainerReader::Open(path_, kOther);
  EXPECT_EQ(other.status().code(), StatusCode::kParseError);
  EXPECT_EQ(other.status().message(), path_ + ": not a other file (wrong magic)");

  constexpr ContainerFormat kNewer{"test", "LMTEST\0\0", 4};
  auto newer = ContainerReader::Open(path_, kNewer);
  EXPECT_EQ(newer.status().code(), StatusCode::kUnsupported);
  EXPECT_EQ(newer.status().message(), path_ + ": test version 3 not supported, this build reads version 4");

  std::string bytes = good;
  bytes[8] = 9;  // the version without its header CRC
  Write(bytes);
  EXPECT_EQ(ContainerReader::Open(path_, kFormat).status().message(),
            path_ + ": header checksum mismatch (corrupt file)");

  bytes = good;
  bytes[90] = 1;  // padding before 'values'
  Write(bytes);
  EXPECT_EQ(ContainerReader::Open(path_, kFormat).status().message(),
            path_ + ": non-zero padding before the chunk at offset 96 (corrupt file)");

  Write(good + "x");
  EXPECT_EQ(ContainerReader::Open(path_, kFormat).status().message(),
            path_ + ": 1 bytes after the end chunk (corrupt file)");

  Write(good);
  auto reader = ContainerReader::Open(path_, kFormat);
  ASSERT_TRUE(reader.ok());
  EXPECT_EQ(reader->Find("missing").status().message(), path_ + ": no chunk 'missing'");
  EXPECT_EQ(reader->Array<float>("values", 5).status().message(),
            path_ + ": chunk 'values' at offset 96: 40 bytes, expected 5 elements of 4 bytes");
  auto fields = reader->Fields(0);
  ASSERT_TRUE(fields.ok());
  int32_t scalar = 0;
  ASSERT_TRUE(fields->Get(&scalar, "scalar").ok());
  EXPECT_EQ(fields->Finish().message(), path_ + ": chunk 'fields' at offset 32: 10 trailing bytes");
}

TEST_F(BinaryContainerTest, TheNextWriterRemovesTheTempFilesOfDeadWritersOnly) {
  WriteSample();
  auto temp_files = [&] {
    std::vector<std::string> names;
    for (const auto& entry : std::filesystem::directory_iterator(dir_)) {
      const std::string name = entry.path().filename().string();
      if (name.find(".tmp.") != std::string::npos) names.push_back(name);
    }
    return names;
  };
  // A child opens a writer, writes half a file, tells us, waits for our word and dies without
  // committing (no destructor runs).
  int ready[2], go[2];
  ASSERT_EQ(pipe(ready), 0);
  ASSERT_EQ(pipe(go), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    auto writer = ContainerWriter::Open(path_, kFormat);
    if (!writer.ok() || !writer->WriteChunk("half", std::vector<uint8_t>(1000, 1)).ok()) _exit(3);
    char c = 0;
    if (write(ready[1], &c, 1) != 1 || read(go[0], &c, 1) != 1) _exit(4);
    _exit(0);
  }
  char c = 0;
  ASSERT_EQ(read(ready[0], &c, 1), 1);
  const std::string child_temp = "file.bin.tmp." + std::to_string(child) + ".";
  ASSERT_EQ(temp_files().size(), 1u);
  EXPECT_EQ(temp_files()[0].rfind(child_temp, 0), 0u);

  // While the child lives, its temporary file stays.
  auto live = ContainerWriter::Open(path_, kFormat);
  ASSERT_TRUE(live.ok());
  EXPECT_EQ(temp_files().size(), 2u);
  ASSERT_TRUE(live->Commit().ok());
  ASSERT_EQ(temp_files().size(), 1u);
  EXPECT_EQ(temp_files()[0].rfind(child_temp, 0), 0u);

  ASSERT_EQ(write(go[1], &c, 1), 1);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  for (int fd : {ready[0], ready[1], go[0], go[1]}) close(fd);
  EXPECT_EQ(temp_files().size(), 1u);  // the dead writer left it behind
  ASSERT_TRUE(ContainerReader::Open(path_, kFormat).ok());  // the target is whole

  // The next writer of the file removes it; its own is renamed into place.
  auto next = ContainerWriter::Open(path_, kFormat);
  ASSERT_TRUE(next.ok());
  const std::vector<std::string> during = temp_files();
  ASSERT_EQ(during.size(), 1u);
  EXPECT_EQ(during[0].rfind("file.bin.tmp." + std::to_string(getpid()) + ".", 0), 0u);
  ASSERT_TRUE(next->Commit().ok());
  EXPECT_TRUE(temp_files().empty());
}

}  // namespace
}  // namespace longmap::core
