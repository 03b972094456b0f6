# ROS 2 parameters of the `vessel_plant` node (dp_vessel_sim), for --params-file:
#   ros2 run dp_vessel_sim vessel_plant --ros-args --params-file config/nodes/vessel_plant.yaml
# Units are in the names (_hz, _s). The vessel, thrusters, plant model, dt and initial
# pose come from the scenario file (default: the installed
# share/dp_config/scenarios/exp6_full_environment_noise.yaml).
/**/vessel_plant:   # any namespace (-r __ns:=/vessel2)
  ros__parameters:
    # The plant owns sim time: it publishes /clock and never listens to it.
    use_sim_time: false
    seed: -1                   # current realisation: -1 = the scenario's seed (as disturbances)
    rtf: 1.0                   # sim seconds per wall second (run-time changeable)
    clock_rate_hz: 5.0         # /clock rate: every sim-time node processes every clock message
    odom_rate_hz: 10.0         # ground truth and thruster state
    command_timeout_s: 1.0     # older command: thrusters ramp to zero
    max_command_lag_s: 0.15    # hold sim time while the newest command lags more (0 = never)
    command_wait_timeout_s: 2.0 # longest such wait (wall s), then the command timeout applies
    max_disturbance_lag_s: 0.75 # hold sim time while a wind/wave wrench lags more (sim s; 0 = never)
    disturbance_timeout_s: 1.0 # older wrench: replaced by zero
    duration_s: 0.0            # 0 = run until shut down
    max_stamp_lead_s: 2.0      # s: drop commands stamped further ahead of the plant's sim time
    max_stamp_age_s: 2.0       # s: drop commands stamped longer before it (docs/decisions.md 2026-12-20)
