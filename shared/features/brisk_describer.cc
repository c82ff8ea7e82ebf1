#include "shared/features/brisk_describer.h"

#include <bit>
#include <cmath>
#include <cstring>
#include <string>

#include "shared/core/check.h"
#include "shared/core/text.h"

namespace longmap::features {

core::Status BriskDescriberOptions::Validate() const {
  if (!(pattern_scale > 0.1f && pattern_scale <= 10.0f)) {
    return core::InvalidArgument(
        "BriskDescriberOptions.pattern_scale: expected in (0.1, 10], got " +
        core::FormatDouble(pattern_scale));
  }
  if (!(keypoint_size_px > 0.0f && keypoint_size_px < 1000.0f)) {
    return core::InvalidArgument(
        "BriskDescriberOptions.keypoint_size_px: expected in (0, 1000) px, got " +
        core::FormatDouble(keypoint_size_px));
  }
  return core::Status::Ok();
}

BriskDescriber::BriskDescriber(const BriskDescriberOptions& options) : options_(options) {
  const core::Status status = options_.Validate();
  LONGMAP_CHECK(status.ok(), status.ToString());
  // Detection parameters (threshold, octaves) are unused: keypoints are always provided.
  brisk_ = cv::BRISK::create(/*thresh=*/30, /*octaves=*/0, options_.pattern_scale);
}

core::Expected<BriskDescriptors> BriskDescriber::Describe(
    const cv::Mat& image, const std::vector<cv::KeyPoint>& keypoints) const {
  if (image.empty() || image.type() != CV_8UC1) {
    return core::InvalidArgument("BriskDescriber::Describe: expected a non-empty 8-bit grey image");
  }
  const int n = static_cast<int>(keypoints.size());
  BriskDescriptors out;
  out.descriptors = cv::Mat::zeros(n, kBriskDescriptorBytes, CV_8UC1);
  out.valid.assign(n, 0);
  out.size_px.assign(n, 0.0f);
  out.angle_deg.assign(n, -1.0f);
  if (n == 0) return out;

  // BRISK erases the keypoints it cannot describe; class_id carries each one's input index
  // through the erasure.
  std::vector<cv::KeyPoint> work(keypoints);
  for (int i = 0; i < n; ++i) {
    if (!(work[i].size > 0.0f)) work[i].size = options_.keypoint_size_px;
    work[i].class_id = i;
  }
  cv::Mat computed;
  try {
    brisk_->compute(image, work, computed);
  } catch (const cv::Exception& e) {
    return core::InvalidArgument(std::string("BriskDescriber::Describe: OpenCV BRISK failed: ") +
                                 e.what());
  }
  LONGMAP_CHECK(
      computed.empty() || (computed.rows == static_cast<int>(work.size()) &&
                           computed.cols == kBriskDescriptorBytes && computed.type() == CV_8UC1),
      "unexpected BRISK descriptor layout");
  for (size_t j = 0; j < work.size(); ++j) {
    const int i = work[j].class_id;
    LONGMAP_CHECK(i >= 0 && i < n && !out.valid[i], "BRISK returned an unknown keypoint");
    std::memcpy(out.descriptors.ptr(i), computed.ptr(static_cast<int>(j)), kBriskDescriptorBytes);
    out.valid[i] = 1;
    out.size_px[i] = work[j].size;
    out.angle_deg[i] = work[j].angle;
    ++out.num_valid;
  }
  return out;
}

core::Expected<BriskDescriptors> BriskDescriber::Describe(
    const cv::Mat& image, const std::vector<cv::Point2f>& points) const {
  std::vector<cv::KeyPoint> keypoints;
  keypoints.reserve(points.size());
  for (const cv::Point2f& p : points) keypoints.emplace_back(p, options_.keypoint_size_px);
  return Describe(image, keypoints);
}

int BriskDescriber::Distance(const uint8_t* a, const uint8_t* b) {
  int distance = 0;
  for (int i = 0; i < kBriskDescriptorBytes; i += 8) {
    uint64_t wa, wb;
    std::memcpy(&wa, a + i, 8);
    std::memcpy(&wb, b + i, 8);
    distance += std::popcount(wa ^ wb);
  }
  return distance;
}

}  // namespace longmap::features
