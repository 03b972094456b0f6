"""The DP graph's contract: topics, QoS, frames and message conversions.

Submodules:

- :mod:`~dp_interfaces.frames`: NED/FRD <-> ENU/FLU math and duck-typed message
  readers/writers (no rclpy; also used by dp_core's bag analysis).
- :mod:`~dp_interfaces.validate`: message validators (no rclpy).
- :mod:`~dp_interfaces.topics`: topic table, QoS profiles, frame ids.
- :mod:`~dp_interfaces.convert`: rclpy message builders and parsers.
- :mod:`~dp_interfaces.node_util`: parameters, diagnostics and ``main()`` for thin nodes.
- :mod:`~dp_interfaces.process`: start nodes as processes, as ``ros2 run`` would.

Importing the package itself imports nothing from ROS.
"""

__version__ = "0.1.0"
