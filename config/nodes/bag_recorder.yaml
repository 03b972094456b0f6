# ROS 2 parameters of the `bag_recorder` node (dp_vessel_sim), for --params-file:
#   ros2 run dp_vessel_sim bag_recorder --ros-args --params-file config/nodes/bag_recorder.yaml
# On a machine with rosbag2 the equivalent is `ros2 bag record -s mcap -a`.
bag_recorder:
  ros__parameters:
    use_sim_time: false   # bag timestamps = wall-clock receive time, like ros2 bag record
    output: ""            # "" = runs/<UTC time>/bag
    # topics: ["/dp/vessel/odom", "/dp/thrusters/command"]   # default: every topic of the graph
