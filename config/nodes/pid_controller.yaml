# ROS 2 parameters of the `pid_controller` node (dp_controller), a drop-in for
# lqg_controller:
#   ros2 run dp_controller pid_controller --ros-args --params-file config/nodes/pid_controller.yaml
# Gains default to config/controller/pid.yaml; override e.g.
#     bandwidth_sway_rad_s: 0.06
/**/pid_controller:   # any namespace (-r __ns:=/vessel2)
  ros__parameters:
    use_sim_time: true
    sensor_timeout_s: 2.0
