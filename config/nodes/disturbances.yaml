# ROS 2 parameters of the `disturbances` node (dp_vessel_sim), for --params-file:
#   ros2 run dp_vessel_sim disturbances --ros-args --params-file config/nodes/disturbances.yaml
# The environment (wind, waves) is the scenario file's environment: section; the current
# acts inside the vessel_plant's step (same section, same seed).
/**/disturbances:   # any namespace (-r __ns:=/vessel2)
  ros__parameters:
    use_sim_time: true
    seed: -1            # -1 = the scenario's seed (same realisation as the batch simulator)
    # Wrench rates (sim Hz), triggered by the plant's odometry (at most its rate).
    waves_rate_hz: 10.0 # first-order wave force: periods down to 3-4 s
    wave_drift_rate_hz: 2.0 # second-order drift: wave-group periods of tens of seconds
    wind_rate_hz: 2.0   # gusts: energy at periods of tens of seconds
    odom_timeout_s: 1.0
