# ROS 2 parameters of the `lqg_controller` node (dp_controller), for --params-file:
#   ros2 run dp_controller lqg_controller --ros-args --params-file config/nodes/lqg_controller.yaml
# The weights default to config/controller/lqg.yaml (installed to
# share/dp_config/controller/lqg.yaml) and are set here only to override
# them; each is a Bryson limit (Q or R = 1/limit^2), run-time changeable, e.g.
#     max_error_surge_m: 2.0
#     max_force_sway_n: 300000.0
#     integral_time_yaw_s: 60.0
#     integral: false
/**/lqg_controller:   # any namespace (-r __ns:=/vessel2)
  ros__parameters:
    use_sim_time: true
    sensor_timeout_s: 2.0      # s: WARN while the newest GPS or gyro reading is older (outage age on /diagnostics)
    sensor_error_s: 30.0       # s: ERROR once the outage is older than this (docs/ros-tooling.md)
    freeze_samples: 3          # identical consecutive fixes/headings = frozen sensor, rejected (0 = off; read-only)
    takeover: true             # started on pushing thrusters (a restart): start from their state, bumplessly
    max_stamp_lead_s: 2.0      # s: drop readings stamped further ahead of the node's sim time
    max_stamp_age_s: 2.0       # s: drop readings stamped longer before it (docs/decisions.md 2026-12-20)
