# Google Tango tablet "Yellowstone": its global-shutter fisheye and IMU, in the sectioned EuRoC
# sensor.yaml form of config/sensors/ (shared/sim/sim_rig.h). The body frame B is the IMU.
#
# Where the numbers come from (../shared/reference/zr300.md §3): maplab 1.3,
# applications/rovioli/share/ncamera-yellowstone.yaml (deleted later in maplab) and
# imu-tango-tablet-yellowstone.yaml.
# - cam0: 640x480, maplab "fisheye" distortion, which is the FOV model (Tango's
#   TANGO_CALIBRATION_EQUIDISTANT; not Kannala-Brandt "equidistant"): w = 0.9287062670037372.
#   T_BS is maplab's T_B_C: about 180 deg about x plus a 13 deg tilt. maplab stores no frame rate:
#   30 Hz is the Tango fisheye's usual rate (not in the source).
# - imu0: the same four sigmas as maplab's ZR300 file (generic defaults, not a fit to this unit),
#   gravity 9.81 (the default). maplab stores no IMU rate: 200 Hz is nominal (not in the source).
# No public source drives a Yellowstone from a Linux host; the file is for replaying its data.
cam0:
  sensor_type: camera
  comment: Tango Yellowstone fisheye (FOV model)
  T_BS:
    cols: 4
    rows: 4
    data: [0.9998817075120781, 0.01499253567117685, -0.003434364115764775, -0.00126853,
           0.01538065079718434, -0.973447516083138, 0.2283930143691436, 0.0102327,
           8.101719716071057e-05, -0.2284188199464249, -0.9735629595103219, 0.00643041,
           0.0, 0.0, 0.0, 1.0]
  rate_hz: 30
  resolution: [640, 480]
  camera_model: pinhole
  intrinsics: [253.1453492590977, 252.1926144811453, 318.2472365884709, 240.7791394623212]
  distortion_model: fov
  distortion_coefficients: [0.9287062670037372]  # w
imu0:
  sensor_type: imu
  comment: Tango Yellowstone IMU
  T_BS:
    cols: 4
    rows: 4
    data: [1.0, 0.0, 0.0, 0.0,
           0.0, 1.0, 0.0, 0.0,
           0.0, 0.0, 1.0, 0.0,
           0.0, 0.0, 0.0, 1.0]
  rate_hz: 200
  gyroscope_noise_density: 7.309e-4      # rad / s / sqrt(Hz)
  gyroscope_random_walk: 1.413e-2        # rad / s^2 / sqrt(Hz)
  accelerometer_noise_density: 1.88e-2   # m / s^2 / sqrt(Hz)
  accelerometer_random_walk: 1.2589e-2   # m / s^3 / sqrt(Hz)
