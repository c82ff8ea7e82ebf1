#include "drivers/v4l2/pixel_format.h"

#include <cstring>

namespace longmap::drivers::v4l2 {

std::string FourCcToString(uint32_t fourcc) {
  std::string s(4, '?');
  for (int i = 0; i < 4; ++i) {
    const char c = static_cast<char>((fourcc >> (8 * i)) & 0xff);
    if (c >= 0x20 && c < 0x7f) s[i] = c;
  }
  return s;
}

int FormatPreference(uint32_t fourcc) {
  switch (fourcc) {
    case kFourCcGrey:
      return 0;
    case kFourCcY8:
      return 1;
    case kFourCcY800:
      return 2;
    case kFourCcRaw8:
      return 3;
    case kFourCcY16:
      return 4;
    case kFourCcYuyv:
      return 5;
    default:
      return -1;
  }
}

int BytesPerPixel(uint32_t fourcc) { return fourcc == kFourCcY16 || fourcc == kFourCcYuyv ? 2 : 1; }

core::Status ConvertToGrey8(uint32_t fourcc, const uint8_t* src, size_t src_bytes, int width,
                            int height, int src_stride, std::vector<uint8_t>* dst) {
  if (FormatPreference(fourcc) < 0) {
    return core::Unsupported("pixel format '" + FourCcToString(fourcc) +
                             "': expected GREY, Y8, Y800, RAW8, Y16 or YUYV");
  }
  const size_t row_bytes = static_cast<size_t>(width) * BytesPerPixel(fourcc);
  if (width <= 0 || height <= 0 || src_stride < 0 || static_cast<size_t>(src_stride) < row_bytes) {
    return core::InvalidArgument(
        "image " + std::to_string(width) + "x" + std::to_string(height) + " with stride " +
        std::to_string(src_stride) +
        ": expected positive size and stride >= " + std::to_string(row_bytes));
  }
  const size_t needed = static_cast<size_t>(src_stride) * (height - 1) + row_bytes;
  if (src_bytes < needed) {
    return core::InvalidArgument("image buffer of " + std::to_string(src_bytes) +
                                 " bytes: expected at least " + std::to_string(needed));
  }
  dst->resize(static_cast<size_t>(width) * height);
  for (int y = 0; y < height; ++y) {
    const uint8_t* row = src + static_cast<size_t>(y) * src_stride;
    uint8_t* out = dst->data() + static_cast<size_t>(y) * width;
    if (BytesPerPixel(fourcc) == 1) {
      std::memcpy(out, row, width);
    } else {
      // Y16: little-endian, so the high byte is the second; YUYV: Y0 U Y1 V, luma at even bytes.
      const int pick = fourcc == kFourCcY16 ? 1 : 0;
      for (int x = 0; x < width; ++x) out[x] = row[2 * x + pick];
    }
  }
  return core::Status::Ok();
}

}  // namespace longmap::drivers::v4l2
