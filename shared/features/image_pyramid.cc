#include "shared/features/image_pyramid.h"

#include <string>

#include <opencv2/video/tracking.hpp>

namespace longmap::features {

core::Status ImagePyramidOptions::Validate() const {
  if (window_size_px < 3 || window_size_px > 101 || window_size_px % 2 == 0) {
    return core::InvalidArgument(
        "ImagePyramidOptions.window_size_px: expected odd in [3, 101] px, "
        "got " +
        std::to_string(window_size_px));
  }
  if (max_level < 0 || max_level > 8) {
    return core::InvalidArgument("ImagePyramidOptions.max_level: expected in [0, 8], got " +
                                 std::to_string(max_level));
  }
  return core::Status::Ok();
}

core::Expected<ImagePyramid> ImagePyramid::Build(const cv::Mat& image,
                                                 const ImagePyramidOptions& options) {
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  if (image.empty() || image.type() != CV_8UC1) {
    return core::InvalidArgument("ImagePyramid::Build: expected a non-empty 8-bit grey image");
  }
  ImagePyramid pyramid;
  pyramid.options_ = options;
  try {
    const cv::Size window(options.window_size_px, options.window_size_px);
    // tryReuseInputImage = false: the pyramid owns its pixels.
    pyramid.num_levels_ =
        cv::buildOpticalFlowPyramid(image, pyramid.levels_, window, options.max_level,
                                    /*withDerivatives=*/true, cv::BORDER_REFLECT_101,
                                    cv::BORDER_CONSTANT, /*tryReuseInputImage=*/false) +
        1;
  } catch (const cv::Exception& e) {
    return core::InvalidArgument(std::string("ImagePyramid::Build: OpenCV failed: ") + e.what());
  }
  return pyramid;
}

}  // namespace longmap::features
