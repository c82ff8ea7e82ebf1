# Intel RealSense ZR300: the fisheye camera (on 8086:0ad0, V4L2) and the motion-module IMU
# (libusb, interface 2), in the sectioned EuRoC sensor.yaml form of config/sensors/ (one section
# per sensor; shared/sim/sim_rig.h describes it). The body frame B is the IMU.
#
# Where the numbers come from (../shared/reference/zr300.md §3; nominal values for a typical
# unit: a real unit should be calibrated with Kalibr, or use the factory FOV calibration the
# device reports):
# - cam0: the ZR300's factory model is FOV ("FTHETA", one parameter w). maplab's Kalibr
#   calibration of a ZR300 (maplab 1.3, applications/rovioli/share/ncamera-zr300.yaml) models the
#   same lens as pinhole-equidistant [278.3073, 278.4918, 315.4152, 234.1953],
#   k = [0.009021, -0.029231, 0.035751, -0.013057]. We fitted the FOV model to that lens in the
#   least-squares sense over incidence angles 0..66.5 deg (radius up to the farthest image edge,
#   324 px): w = 0.922815, fx = 258.1345, fy = 258.3056, principal point kept; residual 0.08 px
#   rms, 0.15 px max. T_BS is maplab's T_B_C (the fisheye's axes are the IMU's: x right, y down,
#   z forward). 30 Hz as maplab_realsense runs it (60 is possible).
# - imu0: accel (~250 Hz) and gyro (~200 Hz) arrive separately and drivers::ImuMerger emits at the
#   gyro times, hence 200 Hz. Noise densities: maplab 1.3 imu-realsense-zr300.yaml
#   (acc_noise_density 0.0188, acc_bias_random_walk_noise_density 1.2589e-2, gyro_noise_density
#   7.309e-4, gyro_bias_random_walk_noise_density 1.413e-2). They are generic defaults (the Tango
#   file has the same four), about 10x above one user's Allan-variance fit (librealsense #798):
#   conservative, which is what that user advised.
cam0:
  sensor_type: camera
  comment: ZR300 fisheye (FOV model fitted to maplab's Kalibr calibration)
  T_BS:
    cols: 4
    rows: 4
    data: [0.99997168, 0.00125931, 0.00741992, 0.01527316092305903,
           -0.00115769, 0.99990570, -0.01368429, -0.007299567877838882,
           -0.00743646, 0.01367531, 0.99987884, -0.00961373829614162,
           0.0, 0.0, 0.0, 1.0]
  rate_hz: 30
  resolution: [640, 480]
  camera_model: pinhole
  intrinsics: [258.1345, 258.3056, 315.4152311480204, 234.1952741200738]  # fu, fv, cu, cv
  distortion_model: fov
  distortion_coefficients: [0.922815]  # w
imu0:
  sensor_type: imu
  comment: ZR300 motion module, accel and gyro merged at the gyro rate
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
