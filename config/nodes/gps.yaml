# ROS 2 parameters of the `gps` node (dp_sensors), for --params-file:
#   ros2 run dp_sensors gps --ros-args --params-file config/nodes/gps.yaml
#   python -m dp_runtime.process run dp_sensors gps --params-file config/nodes/gps.yaml
# ROS parameter files hold plain scalars, so units are in the names (_hz, _m, _s).
# The noise model itself (sigma, rate, datum, bias, dropouts, each with unit and
# source) is config/sensors/pb200.yaml; rate_hz, sigma_m and noise_enabled
# default to that file's values and are set here only to override them, e.g.
#     rate_hz: 5.0
#     sigma_m: 1.5
#     noise_enabled: false
/**/gps:   # any namespace (-r __ns:=/vessel2)
  ros__parameters:
    # The graph runs on the plant's /clock.
    use_sim_time: true
    # sensors_file defaults to the installed share/dp_config/sensors/pb200.yaml.
    # Same stream as dp_core.simulate for scenario seed 0 (seed * 1000 + 11).
    seed: 11
    # No fix when the newest ground truth is older than this (sim s): 1 GPS period.
    odom_timeout_s: 1.0
    frame_id: gps_link
