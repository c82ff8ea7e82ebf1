#pragma once

// The simulated rig: an EuRoC-like stereo pair (the MT9V034 intrinsics and distortion of EuRoC's
// cam0/cam1, 752x480 at 20 Hz, 0.11 m baseline, mounted with sub-degree misalignments) on an
// ADIS16448-like IMU at 200 Hz. The body (IMU) frame is x forward, y left, z up; the cameras look
// along x. config/sensors/sim.yaml holds the same rig (a test keeps the two equal).
// io::ReadRigCalibration reads that file (the whole-rig EuRoC form, shared/io/euroc_rig_file.h).

#include "shared/sensors/rig.h"

namespace longmap::sim {

// The default simulated rig; `stereo` false keeps cam0 only.
sensors::Rig DefaultSimRig(bool stereo = true);
// The same rig rendered at half resolution (376x240: fast tests): f and the principal point halve
// in the pixel-centre convention, u' = (u + 0.5) / 2 - 0.5; the distortion acts on normalized
// coordinates and stays.
sensors::Rig HalfResolutionSimRig(bool stereo = true);

}  // namespace longmap::sim
