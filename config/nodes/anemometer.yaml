# ROS 2 parameters of the `anemometer` node (dp_sensors), for --params-file:
#   ros2 run dp_sensors anemometer --ros-args --params-file config/nodes/anemometer.yaml
#   python -m dp_runtime.process run dp_sensors anemometer --params-file config/nodes/anemometer.yaml
# ROS parameter files hold plain scalars, so units are in the names (_hz, _percent, _deg, _s).
# The noise model itself (each value with unit and source) is config/sensors/pb200.yaml;
# rate_hz, sigma_speed_percent, sigma_direction_deg and noise_enabled default to that
# file's values and are set here only to override them.
/**/anemometer:   # any namespace (-r __ns:=/vessel2)
  ros__parameters:
    # The graph runs on the plant's /clock.
    use_sim_time: true
    # sensors_file defaults to the installed share/dp_config/sensors/pb200.yaml.
    # Same stream as dp_core.simulate for scenario seed 0 (seed * 1000 + 13).
    seed: 13
    # No sample when the newest ground truth is older than this (sim s).
    odom_timeout_s: 1.0
    # No sample when the newest wind field is older than this (sim s): 4 periods of the
    # disturbances node's 2 Hz wind stream.
    wind_timeout_s: 2.0
    frame_id: anemometer_link
