# The simulated rig of `longmap sim` (shared/sim/sim_rig.h), in EuRoC's sensor.yaml form with one
# section per sensor. Body frame = IMU frame: x forward, y left, z up. The cameras look along x
# (x_C = -y_I, y_C = -z_I, z_C = x_I) with sub-degree mounting errors and a 0.11 m baseline; the
# intrinsics and distortion are those of EuRoC's cam0 and cam1, the IMU noise that of the
# ADIS16448 (EuRoC imu0). A unit test keeps this file equal to DefaultSimRig().
cam0:
  sensor_type: camera
  comment: simulated left camera (EuRoC cam0 intrinsics)
  T_BS:
    cols: 4
    rows: 4
    data: [0.004399756232, 0.005205324995, 0.999976773099, 0.02,
           -0.999965952163, 0.007004039414, 0.004363249474, 0.055,
           -0.006981164601, -0.999961923287, 0.005235963831, 0.005,
           0.0, 0.0, 0.0, 1.0]
  rate_hz: 20
  resolution: [752, 480]
  camera_model: pinhole
  intrinsics: [458.654, 457.296, 367.215, 248.375]  # fu, fv, cu, cv
  distortion_model: radial-tangential
  distortion_coefficients: [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]
cam1:
  sensor_type: camera
  comment: simulated right camera (EuRoC cam1 intrinsics)
  T_BS:
    cols: 4
    rows: 4
    data: [-0.005214609181, -0.006126770365, 0.999967634744, 0.021,
           -0.999980311635, -0.003458619277, -0.005235866140, -0.055,
           0.003490586287, -0.999975250013, -0.006108614391, 0.004,
           0.0, 0.0, 0.0, 1.0]
  rate_hz: 20
  resolution: [752, 480]
  camera_model: pinhole
  intrinsics: [457.587, 456.134, 379.999, 255.238]
  distortion_model: radial-tangential
  distortion_coefficients: [-0.28368365, 0.07451284, -0.00010473, -3.55590700e-05]
imu0:
  sensor_type: imu
  comment: simulated ADIS16448 (EuRoC imu0 noise)
  T_BS:
    cols: 4
    rows: 4
    data: [1.0, 0.0, 0.0, 0.0,
           0.0, 1.0, 0.0, 0.0,
           0.0, 0.0, 1.0, 0.0,
           0.0, 0.0, 0.0, 1.0]
  rate_hz: 200
  gyroscope_noise_density: 1.6968e-04     # rad / s / sqrt(Hz)
  gyroscope_random_walk: 1.9393e-05       # rad / s^2 / sqrt(Hz)
  accelerometer_noise_density: 2.0e-3     # m / s^2 / sqrt(Hz)
  accelerometer_random_walk: 3.0e-3       # m / s^3 / sqrt(Hz)
