#pragma once

// Feature track ids: a track is one physical point followed across the frames of one session (and
// across the cameras of a rig: a stereo match carries its left track's id). Ids are sequential
// within a session, drawn from a TrackIdGenerator that the session owns and passes to every
// tracker of the rig, so ids never repeat inside a session and two sessions never share state
// (STYLE.md: no static counters). Global uniqueness across sessions is the map's job: it pairs a
// track with its mission id when it turns tracks into landmarks.

#include <compare>
#include <cstdint>
#include <functional>

namespace longmap::features {

class TrackId {
 public:
  constexpr TrackId() = default;  // invalid: "no track"
  constexpr explicit TrackId(uint64_t value) : value_(value) {}

  constexpr bool valid() const { return value_ != 0; }
  constexpr uint64_t value() const { return value_; }

  friend constexpr auto operator<=>(const TrackId&, const TrackId&) = default;

 private:
  uint64_t value_ = 0;
};

// Hands out 1, 2, 3, ... (0 is the invalid id). Not thread-safe: the VIO core is single-threaded.
class TrackIdGenerator {
 public:
  TrackIdGenerator() = default;
  // Continues after `last_issued` (e.g. a session resumed from a saved state).
  explicit TrackIdGenerator(uint64_t last_issued) : last_(last_issued) {}

  TrackId Next() { return TrackId(++last_); }
  uint64_t last_issued() const { return last_; }

 private:
  uint64_t last_ = 0;
};

}  // namespace longmap::features

template <>
struct std::hash<longmap::features::TrackId> {
  size_t operator()(const longmap::features::TrackId& id) const noexcept {
    return std::hash<uint64_t>()(id.value());
  }
};
