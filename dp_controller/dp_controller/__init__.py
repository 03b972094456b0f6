"""DP controller nodes: lqg_controller and pid_controller."""
