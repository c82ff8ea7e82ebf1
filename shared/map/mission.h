#pragma once

// A mission is one recording session: its sensor rig and its base frame. Each mission has its own
// odometry frame M (where its VIO estimated the vertices); T_G_M places M in the global frame G of
// the multi-session map. A new session's T_G_M is unknown until anchoring aligns it to a mission
// whose base frame is known (maplab's baseframes, "sbk" / "aam").

#include <string>

#include "shared/core/se3.h"
#include "shared/map/id.h"
#include "shared/sensors/rig.h"

namespace longmap::map {

struct Mission {
  MissionId id;
  std::string name;  // free text, e.g. the dataset folder it came from
  sensors::Rig rig;  // the cameras of every vertex of this mission, by index
  core::SE3 T_G_M;
  bool base_frame_known = false;
  // Covariance of T_G_M in the right-perturbation tangent space T = T_hat * Exp(xi),
  // xi = [rho (m); phi (rad)] (core/se3.h order).
  core::Matrix6d T_G_M_covariance = core::Matrix6d::Zero();
};

}  // namespace longmap::map
