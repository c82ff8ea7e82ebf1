#include "shared/io/asl_dataset.h"

#include <cstdlib>
#include <filesystem>
#include <functional>
#include <string_view>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "shared/core/atomic_file.h"
#include "shared/core/text.h"
#include "shared/io/euroc_calibration.h"

namespace longmap::io {
namespace {

namespace fs = std::filesystem;

// Calls `on_line(line_number, fields)` for every data line of a csv: blank lines and '#' lines
// (the header) are skipped, fields are split on ',' and trimmed ('\r' of CRLF files included).
core::Status ForEachCsvLine(
    const std::string& path, size_t num_fields,
    const std::function<core::Status(int, const std::vector<std::string_view>&)>& on_line) {
  LONGMAP_ASSIGN_OR_RETURN(const std::string text, core::ReadFileToString(path));
  const std::string_view view(text);
  int line_number = 0;
  size_t start = 0;
  while (start < view.size()) {
    size_t end = view.find('\n', start);
    if (end == std::string_view::npos) end = view.size();
    ++line_number;
    const std::string_view line = core::Trim(view.substr(start, end - start));
    start = end + 1;
    if (line.empty() || line.front() == '#') continue;
    const std::vector<std::string_view> fields = core::SplitAndTrim(line, ',');
    if (fields.size() != num_fields) {
      return core::ParseError(path + ":" + std::to_string(line_number) + ": expected " +
                              std::to_string(num_fields) + " comma-separated fields, got " +
                              std::to_string(fields.size()));
    }
    LONGMAP_RETURN_IF_ERROR(on_line(line_number, fields));
  }
  return core::Status::Ok();
}

// Enforces strictly increasing timestamps line by line.
class IncreasingTime {
 public:
  explicit IncreasingTime(std::string path) : path_(std::move(path)) {}
  core::Expected<core::TimeNs> Parse(int line_number, std::string_view field) {
    const std::string where = path_ + ":" + std::to_string(line_number) + ": ";
    core::Expected<int64_t> t_ns = core::ParseInt64(field);
    if (!t_ns.ok()) {
      return core::ParseError(where + "field 1 'timestamp [ns]': " + t_ns.status().message());
    }
    if (previous_line_ > 0 && *t_ns <= previous_ns_) {
      return core::ParseError(where + "timestamp " + std::to_string(*t_ns) +
                              " does not increase (line " + std::to_string(previous_line_) +
                              " has " + std::to_string(previous_ns_) + ")");
    }
    previous_ns_ = *t_ns;
    previous_line_ = line_number;
    return *t_ns;
  }

 private:
  std::string path_;
  core::TimeNs previous_ns_ = 0;
  int previous_line_ = 0;
};

}  // namespace

core::Expected<std::vector<AslFrame>> ReadAslCameraCsv(const std::string& path) {
  std::vector<AslFrame> frames;
  IncreasingTime time(path);
  LONGMAP_RETURN_IF_ERROR(ForEachCsvLine(
      path, 2, [&](int line_number, const std::vector<std::string_view>& fields) -> core::Status {
        LONGMAP_ASSIGN_OR_RETURN(const core::TimeNs t_ns, time.Parse(line_number, fields[0]));
        if (fields[1].empty()) {
          return core::ParseError(path + ":" + std::to_string(line_number) +
                                  ": field 2 'filename' is empty");
        }
        frames.push_back({t_ns, std::string(fields[1])});
        return core::Status::Ok();
      }));
  return frames;
}

core::Expected<std::vector<sensors::ImuSample>> ReadAslImuCsv(const std::string& path) {
  static const char* kFieldNames[] = {"timestamp [ns]", "w_RS_S_x", "w_RS_S_y", "w_RS_S_z",
                                      "a_RS_S_x",       "a_RS_S_y", "a_RS_S_z"};
  std::vector<sensors::ImuSample> samples;
  IncreasingTime time(path);
  LONGMAP_RETURN_IF_ERROR(ForEachCsvLine(
      path, 7, [&](int line_number, const std::vector<std::string_view>& fields) -> core::Status {
        sensors::ImuSample sample;
        LONGMAP_ASSIGN_OR_RETURN(sample.t_ns, time.Parse(line_number, fields[0]));
        double values[6];
        for (int i = 0; i < 6; ++i) {
          core::Expected<double> value = core::ParseDouble(fields[static_cast<size_t>(i + 1)]);
          if (!value.ok()) {
            return core::ParseError(path + ":" + std::to_string(line_number) + ": field " +
                                    std::to_string(i + 2) + " '" + kFieldNames[i + 1] +
                                    "': " + value.status().message());
          }
          values[i] = *value;
        }
        sample.gyro_radps = Eigen::Vector3d(values[0], values[1], values[2]);
        sample.accel_mps2 = Eigen::Vector3d(values[3], values[4], values[5]);
        samples.push_back(sample);
        return core::Status::Ok();
      }));
  return samples;
}

core::Expected<cv::Mat> LoadGrayImage(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return core::NotFound(path + ": image file is missing");
  cv::Mat image;
  try {
    image = cv::imread(path, cv::IMREAD_UNCHANGED);
    if (image.empty()) return core::Corrupt(path + ": cannot decode the image");
    if (image.depth() == CV_16U) {
      cv::Mat image_8u;
      image.convertTo(image_8u, CV_8U, 1.0 / 256.0);
      image = image_8u;
    } else if (image.depth() != CV_8U) {
      return core::Unsupported(path + ": image depth is neither 8 nor 16 bit");
    }
    if (image.channels() == 3 || image.channels() == 4) {
      cv::Mat gray;
      cv::cvtColor(image, gray, image.channels() == 3 ? cv::COLOR_BGR2GRAY : cv::COLOR_BGRA2GRAY);
      image = gray;
    } else if (image.channels() != 1) {
      return core::Unsupported(path + ": image has " + std::to_string(image.channels()) +
                               " channels; expected 1, 3 or 4");
    }
  } catch (const cv::Exception& e) {
    return core::Corrupt(path + ": cannot decode the image: " + e.what());
  }
  return image;
}

core::Expected<AslDataset> AslDataset::Open(const std::string& root) {
  AslDataset dataset;
  LONGMAP_ASSIGN_OR_RETURN(dataset.mav0_dir_, ResolveMav0Folder(root));
  LONGMAP_ASSIGN_OR_RETURN(dataset.rig_, ReadEurocRig(dataset.mav0_dir_));
  for (const sensors::RigCamera& camera : dataset.rig_.cameras) {
    LONGMAP_ASSIGN_OR_RETURN(
        std::vector<AslFrame> frames,
        ReadAslCameraCsv(dataset.mav0_dir_ + "/" + camera.label + "/data.csv"));
    dataset.frames_.push_back(std::move(frames));
  }
  LONGMAP_ASSIGN_OR_RETURN(dataset.imu_, ReadAslImuCsv(dataset.mav0_dir_ + "/imu0/data.csv"));
  const std::string ground_truth_path =
      dataset.mav0_dir_ + "/state_groundtruth_estimate0/data.csv";
  std::error_code ec;
  if (fs::exists(ground_truth_path, ec)) {
    LONGMAP_ASSIGN_OR_RETURN(dataset.ground_truth_,
                             ReadTrajectory(ground_truth_path, TrajectoryFormat::kEuroc));
  }
  return dataset;
}

const std::vector<AslFrame>& AslDataset::frames(size_t camera_index) const {
  LONGMAP_CHECK(camera_index < frames_.size(), "camera index out of range");
  return frames_[camera_index];
}

std::string AslDataset::ImagePath(size_t camera_index, size_t frame_index) const {
  const std::vector<AslFrame>& camera_frames = frames(camera_index);
  LONGMAP_CHECK(frame_index < camera_frames.size(), "frame index out of range");
  return mav0_dir_ + "/" + rig_.cameras[camera_index].label + "/data/" +
         camera_frames[frame_index].filename;
}

core::Expected<cv::Mat> AslDataset::LoadImage(size_t camera_index, size_t frame_index) const {
  core::Expected<cv::Mat> image = LoadGrayImage(ImagePath(camera_index, frame_index));
  if (!image.ok()) {
    return core::Status(image.status().code(),
                        image.status().message() + " (" + rig_.cameras[camera_index].label +
                            " frame " + std::to_string(frame_index) + ", t = " +
                            std::to_string(frames_[camera_index][frame_index].t_ns) + " ns)");
  }
  return image;
}

StereoPairing AslDataset::PairFrames(size_t first_camera, size_t second_camera,
                                     core::TimeNs max_offset_ns) const {
  const std::vector<AslFrame>& a = frames(first_camera);
  const std::vector<AslFrame>& b = frames(second_camera);
  StereoPairing pairing;
  // Both lists increase strictly, so one greedy merge pass pairs them; it finds the nearest
  // partner whenever max_offset_ns is below half the frame period.
  size_t i = 0;
  size_t j = 0;
  while (i < a.size() && j < b.size()) {
    const core::TimeNs dt = a[i].t_ns - b[j].t_ns;
    if (std::llabs(dt) <= max_offset_ns) {
      pairing.pairs.emplace_back(i++, j++);
    } else if (dt < 0) {
      ++i;
      ++pairing.unpaired_first;
    } else {
      ++j;
      ++pairing.unpaired_second;
    }
  }
  pairing.unpaired_first += a.size() - i;
  pairing.unpaired_second += b.size() - j;
  return pairing;
}

bool AslDataset::stereo_synchronized() const {
  return num_cameras() >= 2 && PairFrames(0, 1, 0).all_paired();
}

}  // namespace longmap::io
