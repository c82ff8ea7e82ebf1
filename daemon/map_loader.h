#pragma once

// Loads the daemon's localization map file (loc::LoadLocalizationMap: memory-mapped, every
// section checked) into the handle the localization stage takes. Used at start and on SIGHUP.

#include <string>

#include "daemon/localization_stage.h"
#include "shared/core/status.h"

namespace longmap::daemon {

core::Expected<LocalizationMapHandle> LoadMapHandle(const std::string& path);

}  // namespace longmap::daemon
