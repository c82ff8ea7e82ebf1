#include "drivers/sensor_source.h"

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

}  // namespace longmap::drivers
