# ROS 2 parameters of the `gyro` node (dp_sensors), for --params-file:
#   ros2 run dp_sensors gyro --ros-args --params-file config/nodes/gyro.yaml
#   python -m dp_runtime.process run dp_sensors gyro --params-file config/nodes/gyro.yaml
# ROS parameter files hold plain scalars, so units are in the names (_hz, _deg, _s).
# The noise model itself (sigma, rate, bias, dropouts, each with unit and source)
# is config/sensors/pb200.yaml; rate_hz, sigma_deg and noise_enabled default to
# that file's values and are set here only to override them, e.g.
#     rate_hz: 20.0
#     sigma_deg: 0.5
#     noise_enabled: false
/**/gyro:   # any namespace (-r __ns:=/vessel2)
  ros__parameters:
    # The graph runs on the plant's /clock.
    use_sim_time: true
    # sensors_file defaults to the installed share/dp_config/sensors/pb200.yaml.
    # Same stream as dp_core.simulate for scenario seed 0 (seed * 1000 + 12).
    seed: 12
    # No heading when the newest ground truth is older than this (sim s): 5 gyro periods.
    odom_timeout_s: 0.5
    frame_id: imu_link
