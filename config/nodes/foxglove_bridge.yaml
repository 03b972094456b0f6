# ROS 2 parameters of the `foxglove_bridge` node (dp_vessel_sim), for --params-file:
#   ros2 run dp_vessel_sim foxglove_bridge --ros-args --params-file config/nodes/foxglove_bridge.yaml
# Then connect the Foxglove app to ws://127.0.0.1:8765 and import foxglove/dp_layout.json.
/**/foxglove_bridge:   # any namespace (-r __ns:=/vessel2)
  ros__parameters:
    port: 8765            # 0 = any free port (logged)
    host: "127.0.0.1"     # loopback only; 0.0.0.0 serves the whole network
