#include "shared/loc/binary_io.h"

#include <cerrno>
#include <cstring>

namespace longmap::loc {

void Checksum::Update(const void* data, size_t size) {
  constexpr uint64_t kPrime = 1099511628211ull;
  const auto* bytes = static_cast<const unsigned char*>(data);
  size_t i = 0;
  // Word at a time: 8x fewer multiplies than byte-wise FNV, so hashing a 500 MB index costs
  // ~0.1 s instead of ~0.5 s. Still sensitive to every bit and to word order.
  for (; i + 8 <= size; i += 8) {
    uint64_t word;
    std::memcpy(&word, bytes + i, 8);
    hash_ = (hash_ ^ word) * kPrime;
  }
  for (; i < size; ++i) hash_ = (hash_ ^ bytes[i]) * kPrime;
}

core::Expected<BinaryWriter> BinaryWriter::Open(const std::string& path, const char (&magic)[9],
                                                uint32_t version) {
  LONGMAP_ASSIGN_OR_RETURN(core::AtomicFileWriter file, core::AtomicFileWriter::Open(path));
  BinaryWriter writer(std::move(file));
  LONGMAP_RETURN_IF_ERROR(writer.Bytes(magic, 8));
  LONGMAP_RETURN_IF_ERROR(writer.Scalar(version));
  return writer;
}

core::Status BinaryWriter::Bytes(const void* data, size_t size) {
  checksum_.Update(data, size);
  return writer_.Write(data, size);
}

core::Status BinaryWriter::Commit() {
  const uint64_t checksum = checksum_.value();
  LONGMAP_RETURN_IF_ERROR(writer_.Write(&checksum, sizeof(checksum)));
  return writer_.Commit();
}

core::Expected<BinaryReader> BinaryReader::Open(const std::string& path, const char (&magic)[9],
                                                uint32_t* version) {
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) {
    return core::IoError(path + ": cannot open: " + std::strerror(errno));
  }
  // A large buffer: the index is read in a few big arrays, the header in small fields.
  std::setvbuf(file, nullptr, _IOFBF, 1 << 20);
  if (std::fseek(file, 0, SEEK_END) != 0) {
    std::fclose(file);
    return core::IoError(path + ": cannot seek: " + std::strerror(errno));
  }
  const long size = std::ftell(file);
  std::rewind(file);
  BinaryReader reader(path, file, size < 0 ? 0 : static_cast<uint64_t>(size));
  if (reader.size_ < 8 + 4 + 8) {
    return core::Corrupt(path + ": " + std::to_string(reader.size_) +
                         " bytes is too short for a header and checksum (truncated file?)");
  }
  char found[8];
  LONGMAP_RETURN_IF_ERROR(reader.Bytes("magic", found, 8));
  if (std::memcmp(found, magic, 8) != 0) {
    return core::ParseError(path + ": not a '" + std::string(magic) + "' file (wrong magic)");
  }
  LONGMAP_RETURN_IF_ERROR(reader.Scalar("version", version));
  return reader;
}

core::Status BinaryReader::Bytes(const char* field, void* data, size_t size) {
  // The trailing 8 checksum bytes are not payload.
  if (size > Remaining() || Remaining() - size < sizeof(uint64_t)) {
    return Error(field, "file ends after " + std::to_string(size_) +
                            " bytes (truncated file)");
  }
  if (size > 0 && std::fread(data, 1, size, file_.get()) != size) {
    return core::IoError(path_ + ": field '" + field + "': read failed: " + std::strerror(errno));
  }
  position_ += size;
  checksum_.Update(data, size);
  return core::Status::Ok();
}

core::Status BinaryReader::Finish() {
  if (Remaining() != sizeof(uint64_t)) {
    return Error("checksum", std::to_string(Remaining() - sizeof(uint64_t)) +
                                 " unexpected bytes before the checksum");
  }
  uint64_t stored = 0;
  if (std::fread(&stored, 1, sizeof(stored), file_.get()) != sizeof(stored)) {
    return core::IoError(path_ + ": field 'checksum': read failed");
  }
  position_ += sizeof(stored);
  if (stored != checksum_.value()) {
    return Error("checksum", "stored checksum does not match the content (corrupt file)");
  }
  return core::Status::Ok();
}

core::Status BinaryReader::Error(const char* field, const std::string& message) const {
  return core::Corrupt(path_ + ": field '" + field + "': " + message);
}

}  // namespace longmap::loc
