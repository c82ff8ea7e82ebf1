#pragma once

// The pixel formats the camera accepts and their conversion to 8-bit grey. Only uncompressed
// monochrome-capable formats: GREY (what mainline uvcvideo calls Y8 / Y800, and what Intel's
// newer uvcvideo patches call the ZR300 fisheye's RAW8), RAW8 (Intel's older patches), Y16
// (little-endian 16 bit: the high byte is kept) and YUYV (the luma bytes are kept). We convert
// ourselves rather than through libv4l2, so the format the device really sends stays visible.

#include <cstdint>
#include <string>
#include <vector>

#include "shared/core/status.h"

namespace longmap::drivers::v4l2 {

constexpr uint32_t FourCc(char a, char b, char c, char d) {
  return static_cast<uint32_t>(static_cast<uint8_t>(a)) |
         (static_cast<uint32_t>(static_cast<uint8_t>(b)) << 8) |
         (static_cast<uint32_t>(static_cast<uint8_t>(c)) << 16) |
         (static_cast<uint32_t>(static_cast<uint8_t>(d)) << 24);
}

constexpr uint32_t kFourCcGrey = FourCc('G', 'R', 'E', 'Y');
constexpr uint32_t kFourCcY8 = FourCc('Y', '8', ' ', ' ');
constexpr uint32_t kFourCcY800 = FourCc('Y', '8', '0', '0');
constexpr uint32_t kFourCcRaw8 = FourCc('R', 'A', 'W', '8');
constexpr uint32_t kFourCcY16 = FourCc('Y', '1', '6', ' ');
constexpr uint32_t kFourCcYuyv = FourCc('Y', 'U', 'Y', 'V');

// "GREY"; non-printable bytes as '?'.
std::string FourCcToString(uint32_t fourcc);

// Rank of an accepted format (0 = best: native 8-bit needs no conversion), or -1 if not accepted.
int FormatPreference(uint32_t fourcc);
int BytesPerPixel(uint32_t fourcc);  // of an accepted format

// Converts `height` rows of `width` pixels from `src` (rows `src_stride` bytes apart, `src_bytes`
// bytes in all) to tightly packed grey (*dst resized to width * height).
core::Status ConvertToGrey8(uint32_t fourcc, const uint8_t* src, size_t src_bytes, int width,
                            int height, int src_stride, std::vector<uint8_t>* dst);

}  // namespace longmap::drivers::v4l2
