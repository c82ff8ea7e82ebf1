#include "shared/core/log.h"

#include <spdlog/sinks/stdout_color_sinks.h>

namespace longmap::core {

spdlog::logger& Logger() {
  static const std::shared_ptr<spdlog::logger> logger = [] {
    auto l = spdlog::stderr_color_mt("longmap");
    l->set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");
    return l;
  }();
  return *logger;
}

Status SetLogLevel(const std::string& level) {
  const spdlog::level::level_enum parsed = spdlog::level::from_str(level);
  // from_str maps anything unknown to "off"; only "off" itself may mean off.
  if (parsed == spdlog::level::off && level != "off") {
    return InvalidArgument("log level '" + level +
                           "': expected one of trace, debug, info, warn, error, off");
  }
  Logger().set_level(parsed);
  return Status::Ok();
}

}  // namespace longmap::core
