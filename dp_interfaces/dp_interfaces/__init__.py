"""The DP graph's contract: topics, QoS, frame ids and message conversions.

Submodules:

- :mod:`~dp_interfaces.frames`: frame ids, stamps and duck-typed message
  readers/writers on the frame maths of :mod:`dp_core.frames` (no rclpy; also
  used by :mod:`dp_analysis` on bag messages).
- :mod:`~dp_interfaces.validate`: message validators (no rclpy).
- :mod:`~dp_interfaces.topics`: topic table and QoS profiles.
- :mod:`~dp_interfaces.convert`: rclpy message builders and parsers.

Importing the package itself imports nothing from ROS.
"""

__version__ = "0.1.0"
