# ROS 2 parameters of the `bag_recorder` node (dp_vessel_sim), for --params-file:
#   ros2 run dp_vessel_sim bag_recorder --ros-args --params-file config/nodes/bag_recorder.yaml
# On a machine with rosbag2 the equivalent is `ros2 bag record -s mcap --use-sim-time -a`.
/**/bag_recorder:   # any namespace (-r __ns:=/vessel2)
  ros__parameters:
    use_sim_time: true    # log time = sim time (/clock), like ros2 bag record --use-sim-time
    output: ""            # "" = runs/<UTC time>/bag
    tf: true              # also write /tf and /tf_static
    # topics: ["dp/vessel/odom", "dp/thrusters/command"]   # default: every topic of the graph but dp/setpoint
