longmap_add_test(vio_test imu_preintegration_test.cc LIBS longmap::vio)
