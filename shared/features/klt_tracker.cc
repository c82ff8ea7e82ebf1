#include "shared/features/klt_tracker.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <opencv2/video/tracking.hpp>

#include "shared/core/text.h"

namespace longmap::features {
namespace {

core::Status Invalid(const std::string& field, const std::string& expected, double value) {
  return core::InvalidArgument("KltOptions." + field + ": expected " + expected + ", got " +
                               core::FormatDouble(value));
}

}  // namespace

core::Status KltOptions::Validate() const {
  if (window_size_px < 3 || window_size_px > 101 || window_size_px % 2 == 0) {
    return Invalid("window_size_px", "odd in [3, 101] px", window_size_px);
  }
  if (max_level < 0 || max_level > 8) return Invalid("max_level", "in [0, 8]", max_level);
  if (max_iterations < 1) return Invalid("max_iterations", ">= 1", max_iterations);
  if (!(epsilon_px > 0.0 && epsilon_px < 1.0)) {
    return Invalid("epsilon_px", "in (0, 1) px", epsilon_px);
  }
  if (!(min_eigen_threshold >= 0.0 && std::isfinite(min_eigen_threshold))) {
    return Invalid("min_eigen_threshold", ">= 0", min_eigen_threshold);
  }
  if (!std::isfinite(max_forward_backward_error_px)) {
    return Invalid("max_forward_backward_error_px", "a finite distance in px",
                   max_forward_backward_error_px);
  }
  if (!(border_px >= 0.0 && border_px < 1e4)) return Invalid("border_px", ">= 0 px", border_px);
  return core::Status::Ok();
}

core::Expected<KltResult> TrackKlt(const ImagePyramid& from, const ImagePyramid& to,
                                   const std::vector<cv::Point2f>& points,
                                   const std::vector<cv::Point2f>* initial_guess,
                                   const KltOptions& options) {
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  if (from.empty() || to.empty() || from.width() != to.width() || from.height() != to.height()) {
    return core::InvalidArgument(
        "TrackKlt: expected two non-empty pyramids of the same size, got " +
        std::to_string(from.width()) + "x" + std::to_string(from.height()) + " and " +
        std::to_string(to.width()) + "x" + std::to_string(to.height()));
  }
  if (options.window_size_px > from.options().window_size_px ||
      options.window_size_px > to.options().window_size_px) {
    return core::InvalidArgument("TrackKlt: KltOptions.window_size_px " +
                                 std::to_string(options.window_size_px) +
                                 " is larger than the window the pyramids were built for");
  }
  if (initial_guess != nullptr && initial_guess->size() != points.size()) {
    return core::InvalidArgument("TrackKlt: " + std::to_string(initial_guess->size()) +
                                 " initial guesses for " + std::to_string(points.size()) +
                                 " points");
  }
  KltResult result;
  const size_t n = points.size();
  result.outcomes.assign(n, KltOutcome::kLost);
  result.points = initial_guess != nullptr ? *initial_guess : points;
  if (n == 0) return result;

  const cv::Size window(options.window_size_px, options.window_size_px);
  const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS,
                                  options.max_iterations, options.epsilon_px);
  const int max_level = std::min({options.max_level, from.num_levels() - 1, to.num_levels() - 1});
  std::vector<uint8_t> status;
  std::vector<float> error;
  try {
    cv::calcOpticalFlowPyrLK(from.levels(), to.levels(), points, result.points, status, error,
                             window, max_level, criteria, cv::OPTFLOW_USE_INITIAL_FLOW,
                             options.min_eigen_threshold);
  } catch (const cv::Exception& e) {
    return core::InvalidArgument(std::string("TrackKlt: OpenCV failed: ") + e.what());
  }

  const float x_max = static_cast<float>(to.width() - 1 - options.border_px);
  const float y_max = static_cast<float>(to.height() - 1 - options.border_px);
  const float lo = static_cast<float>(options.border_px);
  std::vector<int> forward;  // indices that passed the forward track
  forward.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    const cv::Point2f& p = result.points[i];
    if (!status[i] || !std::isfinite(p.x) || !std::isfinite(p.y)) continue;  // kLost
    if (p.x < lo || p.y < lo || p.x > x_max || p.y > y_max) {
      result.outcomes[i] = KltOutcome::kOutOfImage;
      continue;
    }
    forward.push_back(static_cast<int>(i));
  }

  if (options.max_forward_backward_error_px > 0.0 && !forward.empty()) {
    std::vector<cv::Point2f> there, back;
    there.reserve(forward.size());
    back.reserve(forward.size());
    for (int i : forward) {
      there.push_back(result.points[i]);
      // The backward search starts where the forward seed says the point came from (the
      // forward result minus the predicted flow), not at the original point: seeded with the
      // answer, the check could not fail.
      const cv::Point2f predicted_flow =
          initial_guess != nullptr ? (*initial_guess)[i] - points[i] : cv::Point2f(0.0f, 0.0f);
      back.push_back(result.points[i] - predicted_flow);
    }
    try {
      cv::calcOpticalFlowPyrLK(to.levels(), from.levels(), there, back, status, error, window,
                               max_level, criteria, cv::OPTFLOW_USE_INITIAL_FLOW,
                               options.min_eigen_threshold);
    } catch (const cv::Exception& e) {
      return core::InvalidArgument(std::string("TrackKlt: OpenCV failed (backward): ") + e.what());
    }
    const double max_sq =
        options.max_forward_backward_error_px * options.max_forward_backward_error_px;
    for (size_t j = 0; j < forward.size(); ++j) {
      const cv::Point2f d = back[j] - points[forward[j]];
      const bool ok = status[j] && d.x * d.x + d.y * d.y <= max_sq;
      result.outcomes[forward[j]] = ok ? KltOutcome::kTracked : KltOutcome::kForwardBackward;
    }
  } else {
    for (int i : forward) result.outcomes[i] = KltOutcome::kTracked;
  }

  for (KltOutcome o : result.outcomes) {
    switch (o) {
      case KltOutcome::kTracked:
        ++result.num_tracked;
        break;
      case KltOutcome::kLost:
        ++result.num_lost;
        break;
      case KltOutcome::kOutOfImage:
        ++result.num_out_of_image;
        break;
      case KltOutcome::kForwardBackward:
        ++result.num_forward_backward;
        break;
    }
  }
  return result;
}

}  // namespace longmap::features
