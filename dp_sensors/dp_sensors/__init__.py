"""DP simulator sensor nodes: gps (NavSatFix) and gyro (Imu) on the ground-truth odometry."""
