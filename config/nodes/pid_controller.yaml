# ROS 2 parameters of the `pid_controller` node (dp_controller), a drop-in for
# lqg_controller:
#   ros2 run dp_controller pid_controller --ros-args --params-file config/nodes/pid_controller.yaml
# Gains default to config/controller/pid.yaml; override e.g.
#     bandwidth_sway_rad_s: 0.06
/**/pid_controller:   # any namespace (-r __ns:=/vessel2)
  ros__parameters:
    use_sim_time: true
    sensor_timeout_s: 2.0      # s: WARN while the newest GPS or gyro reading is older (outage age on /diagnostics)
    sensor_error_s: 30.0       # s: ERROR once the outage is older than this (docs/ros-tooling.md)
    freeze_samples: 3          # identical consecutive fixes/headings = frozen sensor, rejected (0 = off; read-only)
    takeover: true             # started on pushing thrusters (a restart): start from their state, bumplessly
    max_stamp_lead_s: 2.0      # s: drop readings stamped further ahead of the node's sim time
    max_stamp_age_s: 2.0       # s: drop readings stamped longer before it (docs/decisions.md 2026-12-20)
