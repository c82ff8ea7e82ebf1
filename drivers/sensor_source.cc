#include "drivers/sensor_source.h"

#include "shared/core/check.h"

namespace longmap::drivers {

const char* StreamHealthName(StreamHealth health) {
  switch (health) {
    case StreamHealth::kStopped:
      return "stopped";
    case StreamHealth::kStreaming:
      return "streaming";
    case StreamHealth::kDegraded:
      return "degraded";
    case StreamHealth::kLost:
      return "lost";
  }
  return "unknown";
}

std::vector<HealthChange> TakeHealthChanges(const std::vector<StreamStatus>& streams,
                                            std::vector<StreamHealth>* notified) {
  LONGMAP_CHECK(notified->size() == streams.size(), "TakeHealthChanges: one entry per stream");
  std::vector<HealthChange> changes;
  for (size_t s = 0; s < streams.size(); ++s) {
    if (streams[s].health == (*notified)[s]) continue;
    (*notified)[s] = streams[s].health;
    changes.push_back({streams[s].name, streams[s].health});
  }
  return changes;
}

}  // namespace longmap::drivers
