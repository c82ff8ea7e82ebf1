#pragma once

// Logging through spdlog, always to stderr: stdout carries the CLI's results and its --json line.

#include <string>

#include <spdlog/spdlog.h>

#include "shared/core/status.h"

namespace longmap::core {

// The process's logger ("longmap", stderr, created on first use).
spdlog::logger& Logger();
// "trace", "debug", "info", "warn", "error", "off".
Status SetLogLevel(const std::string& level);

}  // namespace longmap::core

#define LONGMAP_LOG_DEBUG(...) ::longmap::core::Logger().debug(__VA_ARGS__)
#define LONGMAP_LOG_INFO(...) ::longmap::core::Logger().info(__VA_ARGS__)
#define LONGMAP_LOG_WARN(...) ::longmap::core::Logger().warn(__VA_ARGS__)
#define LONGMAP_LOG_ERROR(...) ::longmap::core::Logger().error(__VA_ARGS__)
