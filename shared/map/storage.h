#pragma once

// Map files: a format of the core binary container (shared/core/binary_container.h), its
// records described in storage.cc.
//
// SaveMap writes through core::AtomicFileWriter: a crash at any moment leaves the previous file or
// the new one. LoadMap returns the whole map or an error naming the file and what is wrong
// (truncated, checksum mismatch, not a map file, "version X not supported", bad values); it never
// returns part of a map. Every length read from the file is bounds-checked before anything is
// allocated for it.

#include <cstdint>
#include <string>

#include "shared/core/progress.h"
#include "shared/core/status.h"
#include "shared/map/map.h"

namespace longmap::map {

// The format this build writes. It reads exactly this version and rejects others with
// "version X not supported"; a later build that changes the format bumps it and keeps a reader
// for every version it still accepts.
constexpr uint32_t kMapFormatVersion = 2;

// `progress`, if given, counts vertices.
core::Status SaveMap(const Map& map, const std::string& path,
                     core::ProgressReporter* progress = nullptr);
core::Expected<Map> LoadMap(const std::string& path, core::ProgressReporter* progress = nullptr);

}  // namespace longmap::map
