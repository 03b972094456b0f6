"""Runtime of the DP simulator's nodes (rclpy).

- :mod:`~dp_runtime.params`: declared parameters with ranges, start-up errors.
- :mod:`~dp_runtime.diagnostics`: dropped-input counts and the ``/diagnostics`` status.
- :mod:`~dp_runtime.node`: sim time, validated subscriptions and the ``main()``
  of every node.
- :mod:`~dp_runtime.process`: start a node as its own process exactly as
  ``ros2 run`` would (the executable under ``install/<pkg>/lib/<pkg>/``), and
  stop it by its process group.
"""

__version__ = "0.1.0"
