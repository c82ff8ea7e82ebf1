#include "shared/io/asl_dataset_writer.h"

#include <fcntl.h>
#include <stdio.h>  // renameat2
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <optional>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "shared/core/atomic_file.h"
#include "shared/io/calibration_yaml.h"
#include "shared/io/euroc_calibration.h"

namespace longmap::io {
namespace {

namespace fs = std::filesystem;

// csv lines are batched into writes of about this size instead of one syscall per line.
constexpr size_t kCsvFlushBytes = 1 << 20;

constexpr const char* kCameraCsvHeader = "#timestamp [ns],filename\n";
constexpr const char* kImuCsvHeader =
    "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],"
    "a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\n";

std::string ErrnoText() { return std::strerror(errno); }

// A csv being built with the atomic writer, plus the last timestamp written to it.
struct CsvStream {
  core::AtomicFileWriter file;
  std::string buffer;
  std::optional<core::TimeNs> last_t_ns;

  core::Status Append(const std::string& line) {
    buffer += line;
    return buffer.size() >= kCsvFlushBytes ? Flush() : core::Status::Ok();
  }
  core::Status Flush() {
    const core::Status status = file.Write(buffer);
    buffer.clear();
    return status;
  }
};

core::Expected<CsvStream> OpenCsv(const std::string& path, const char* header) {
  LONGMAP_ASSIGN_OR_RETURN(core::AtomicFileWriter file, core::AtomicFileWriter::Open(path));
  return CsvStream{std::move(file), header, std::nullopt};
}

// Images live inside the temporary folder, which is invisible until Finish(), so a plain write
// is enough here; Finish() makes them durable with one syncfs() instead of one fsync per image.
core::Status WriteWholeFile(const std::string& path, const std::vector<uchar>& bytes) {
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr) return core::IoError(path + ": cannot create file: " + ErrnoText());
  const size_t written = std::fwrite(bytes.data(), 1, bytes.size(), file);
  const int close_rc = std::fclose(file);
  if (written != bytes.size() || close_rc != 0) {
    return core::IoError(path + ": write failed: " + ErrnoText());
  }
  return core::Status::Ok();
}

// Only a missing path, an empty folder or an ASL dataset may be replaced: a mistyped root must
// never delete someone's home folder.
core::Status CheckReplaceable(const std::string& root) {
  std::error_code ec;
  const fs::file_status status = fs::symlink_status(root, ec);
  if (!fs::exists(status)) return core::Status::Ok();
  if (!fs::is_directory(status)) {
    return core::FailedPrecondition(root + ": exists and is not a folder; refusing to replace it");
  }
  if (fs::is_empty(root, ec) || fs::is_directory(root + "/mav0", ec)) return core::Status::Ok();
  return core::FailedPrecondition(root +
                                  ": exists and is not an ASL dataset (no mav0/ inside); "
                                  "refusing to replace it");
}

core::Status CreateFolder(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return core::IoError(dir + ": cannot create folder: " + ec.message());
  return core::Status::Ok();
}

core::Status SyncFileSystemOf(const std::string& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return core::IoError(dir + ": cannot open folder to sync: " + ErrnoText());
  const int rc = ::syncfs(fd);
  ::close(fd);
  if (rc != 0) return core::IoError(dir + ": syncfs failed: " + ErrnoText());
  return core::Status::Ok();
}

std::string NormalizedRoot(const std::string& root) {
  fs::path path = fs::path(root).lexically_normal();
  if (path.filename().empty()) path = path.parent_path();  // "out/" -> "out"
  return path.string();
}

}  // namespace

core::Status AslDatasetWriterOptions::Validate() const {
  if (png_compression < 0 || png_compression > 9) {
    return core::InvalidArgument("png_compression must be in [0, 9], got " +
                                 std::to_string(png_compression));
  }
  return core::Status::Ok();
}

struct AslDatasetWriter::State {
  std::string root;
  std::string temp_root;
  std::string mav0;
  sensors::Rig rig;
  AslDatasetWriterOptions options;
  std::vector<CsvStream> camera_csvs;
  std::optional<CsvStream> imu_csv;
  std::optional<Trajectory> ground_truth;
  size_t num_images = 0;
  size_t num_imu_samples = 0;
  core::Status io_failure;  // sticky: after a failed write the dataset cannot be finished
  bool finished = false;
};

AslDatasetWriter::AslDatasetWriter(std::unique_ptr<State> state) : state_(std::move(state)) {}
AslDatasetWriter::AslDatasetWriter(AslDatasetWriter&&) noexcept = default;

AslDatasetWriter::~AslDatasetWriter() {
  if (!state_ || state_->finished) return;
  state_->camera_csvs.clear();  // their destructors unlink the temporary csv files
  state_->imu_csv.reset();
  std::error_code ec;
  fs::remove_all(state_->temp_root, ec);
}

core::Expected<AslDatasetWriter> AslDatasetWriter::Create(const std::string& root,
                                                          const sensors::Rig& rig,
                                                          const AslDatasetWriterOptions& options) {
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  LONGMAP_RETURN_IF_ERROR(rig.Validate().WithContext("ASL dataset " + root));
  auto state = std::make_unique<State>();
  state->root = NormalizedRoot(root);
  state->temp_root = state->root + ".tmp-" + std::to_string(::getpid());
  state->mav0 = state->temp_root + "/mav0";
  state->rig = rig;
  state->options = options;
  LONGMAP_RETURN_IF_ERROR(CheckReplaceable(state->root));
  std::error_code ec;
  if (fs::exists(fs::symlink_status(state->temp_root, ec))) {
    return core::FailedPrecondition(state->temp_root +
                                    ": already exists (another writer of this process?)");
  }
  // From here on the writer owns the temporary folder, and its destructor removes it on error.
  AslDatasetWriter writer(std::move(state));
  State& s = *writer.state_;
  for (size_t i = 0; i < rig.cameras.size(); ++i) {
    const std::string dir = s.mav0 + "/cam" + std::to_string(i);
    LONGMAP_RETURN_IF_ERROR(CreateFolder(dir + "/data"));
    LONGMAP_ASSIGN_OR_RETURN(CsvStream csv, OpenCsv(dir + "/data.csv", kCameraCsvHeader));
    s.camera_csvs.push_back(std::move(csv));
  }
  LONGMAP_RETURN_IF_ERROR(CreateFolder(s.mav0 + "/imu0"));
  LONGMAP_ASSIGN_OR_RETURN(CsvStream imu_csv, OpenCsv(s.mav0 + "/imu0/data.csv", kImuCsvHeader));
  s.imu_csv.emplace(std::move(imu_csv));
  return writer;
}

core::Status AslDatasetWriter::AddImage(size_t camera_index, core::TimeNs t_ns,
                                        const cv::Mat& image) {
  State& s = *state_;
  if (s.finished) return core::FailedPrecondition(s.root + ": AddImage after Finish()");
  LONGMAP_RETURN_IF_ERROR(s.io_failure);
  if (camera_index >= s.camera_csvs.size()) {
    return core::InvalidArgument(s.root + ": camera index " + std::to_string(camera_index) +
                                 " out of range (the rig has " +
                                 std::to_string(s.camera_csvs.size()) + " cameras)");
  }
  const std::string label = "cam" + std::to_string(camera_index);
  const std::string what = s.root + ": " + label + " image at t = " + std::to_string(t_ns) + " ns";
  CsvStream& csv = s.camera_csvs[camera_index];
  if (csv.last_t_ns.has_value() && t_ns <= *csv.last_t_ns) {
    return core::InvalidArgument(what + ": timestamp does not increase (previous " +
                                 std::to_string(*csv.last_t_ns) + " ns)");
  }
  const sensors::Camera& camera = s.rig.cameras[camera_index].camera;
  if (image.cols != camera.width() || image.rows != camera.height()) {
    return core::InvalidArgument(what + ": size " + std::to_string(image.cols) + "x" +
                                 std::to_string(image.rows) + " differs from the calibrated " +
                                 std::to_string(camera.width()) + "x" +
                                 std::to_string(camera.height()));
  }
  if ((image.depth() != CV_8U && image.depth() != CV_16U) ||
      (image.channels() != 1 && image.channels() != 3 && image.channels() != 4)) {
    return core::InvalidArgument(what + ": must be 8- or 16-bit with 1, 3 or 4 channels");
  }
  std::vector<uchar> png;
  try {
    if (!cv::imencode(".png", image, png,
                      {cv::IMWRITE_PNG_COMPRESSION, s.options.png_compression})) {
      return core::InvalidArgument(what + ": PNG encoding failed");
    }
  } catch (const cv::Exception& e) {
    return core::InvalidArgument(what + ": PNG encoding failed: " + e.what());
  }
  const std::string filename = std::to_string(t_ns) + ".png";
  core::Status status = WriteWholeFile(s.mav0 + "/" + label + "/data/" + filename, png);
  if (status.ok()) status = csv.Append(std::to_string(t_ns) + "," + filename + "\n");
  if (!status.ok()) {
    s.io_failure = status;
    return status;
  }
  csv.last_t_ns = t_ns;
  ++s.num_images;
  return core::Status::Ok();
}

core::Status AslDatasetWriter::AddImu(const sensors::ImuSample& sample) {
  State& s = *state_;
  if (s.finished) return core::FailedPrecondition(s.root + ": AddImu after Finish()");
  LONGMAP_RETURN_IF_ERROR(s.io_failure);
  CsvStream& csv = *s.imu_csv;
  if (csv.last_t_ns.has_value() && sample.t_ns <= *csv.last_t_ns) {
    return core::InvalidArgument(s.root + ": IMU sample at t = " + std::to_string(sample.t_ns) +
                                 " ns: timestamp does not increase (previous " +
                                 std::to_string(*csv.last_t_ns) + " ns)");
  }
  if (!sample.gyro_radps.allFinite() || !sample.accel_mps2.allFinite()) {
    return core::InvalidArgument(s.root + ": IMU sample at t = " + std::to_string(sample.t_ns) +
                                 " ns is not finite");
  }
  std::string line = std::to_string(sample.t_ns);
  for (int i = 0; i < 3; ++i) line += "," + core::FormatDouble(sample.gyro_radps[i]);
  for (int i = 0; i < 3; ++i) line += "," + core::FormatDouble(sample.accel_mps2[i]);
  const core::Status status = csv.Append(line + "\n");
  if (!status.ok()) {
    s.io_failure = status;
    return status;
  }
  csv.last_t_ns = sample.t_ns;
  ++s.num_imu_samples;
  return core::Status::Ok();
}

core::Status AslDatasetWriter::SetGroundTruth(const Trajectory& ground_truth) {
  for (size_t i = 1; i < ground_truth.poses.size(); ++i) {
    if (ground_truth.poses[i].t_ns <= ground_truth.poses[i - 1].t_ns) {
      return core::InvalidArgument(state_->root + ": ground truth pose " + std::to_string(i) +
                                   " at t = " + std::to_string(ground_truth.poses[i].t_ns) +
                                   " ns does not increase");
    }
  }
  state_->ground_truth = ground_truth;
  return core::Status::Ok();
}

core::Status AslDatasetWriter::Finish() {
  State& s = *state_;
  if (s.finished) return core::FailedPrecondition(s.root + ": Finish() called twice");
  LONGMAP_RETURN_IF_ERROR(s.io_failure);
  for (CsvStream& csv : s.camera_csvs) {
    LONGMAP_RETURN_IF_ERROR(csv.Flush());
    LONGMAP_RETURN_IF_ERROR(csv.file.Commit());
  }
  LONGMAP_RETURN_IF_ERROR(s.imu_csv->Flush());
  LONGMAP_RETURN_IF_ERROR(s.imu_csv->file.Commit());
  LONGMAP_RETURN_IF_ERROR(WriteEurocRig(s.mav0, s.rig));
  if (s.ground_truth.has_value()) {
    const std::string dir = s.mav0 + "/state_groundtruth_estimate0";
    LONGMAP_RETURN_IF_ERROR(CreateFolder(dir));
    LONGMAP_RETURN_IF_ERROR(
        WriteTrajectory(dir + "/data.csv", *s.ground_truth, TrajectoryFormat::kEuroc));
  }
  LONGMAP_RETURN_IF_ERROR(SyncFileSystemOf(s.temp_root));

  // The new dataset is complete; only now may it replace an old one.
  LONGMAP_RETURN_IF_ERROR(CheckReplaceable(s.root));
  std::error_code ec;
  const bool replacing = fs::exists(fs::symlink_status(s.root, ec));
  std::string leftover;  // where the old dataset sits after the swap
  if (!replacing) {
    if (::rename(s.temp_root.c_str(), s.root.c_str()) != 0) {
      return core::IoError(s.root + ": rename from " + s.temp_root + " failed: " + ErrnoText());
    }
  } else if (::renameat2(AT_FDCWD, s.temp_root.c_str(), AT_FDCWD, s.root.c_str(),
                         RENAME_EXCHANGE) == 0) {
    leftover = s.temp_root;  // the swap put the old dataset at the temporary name
  } else if (errno == EINVAL || errno == ENOSYS) {
    // No atomic exchange on this file system: move the old one aside for the short gap.
    leftover = s.root + ".old-" + std::to_string(::getpid());
    if (::rename(s.root.c_str(), leftover.c_str()) != 0) {
      return core::IoError(s.root + ": cannot move the old dataset aside: " + ErrnoText());
    }
    if (::rename(s.temp_root.c_str(), s.root.c_str()) != 0) {
      const std::string error = ErrnoText();
      (void)::rename(leftover.c_str(), s.root.c_str());
      return core::IoError(s.root + ": rename from " + s.temp_root + " failed: " + error);
    }
  } else {
    return core::IoError(s.root + ": exchange with " + s.temp_root + " failed: " + ErrnoText());
  }
  s.finished = true;
  const std::string parent = fs::path(s.root).parent_path().string();
  LONGMAP_RETURN_IF_ERROR(core::FsyncDirectory(parent.empty() ? "." : parent));
  if (!leftover.empty()) {
    fs::remove_all(leftover, ec);
    if (ec) {
      return core::IoError(s.root + ": written, but the old dataset at " + leftover +
                           " could not be removed: " + ec.message());
    }
  }
  return core::Status::Ok();
}

const std::string& AslDatasetWriter::root() const { return state_->root; }
const std::string& AslDatasetWriter::temp_root() const { return state_->temp_root; }
size_t AslDatasetWriter::num_images() const { return state_->num_images; }
size_t AslDatasetWriter::num_imu_samples() const { return state_->num_imu_samples; }

}  // namespace longmap::io
