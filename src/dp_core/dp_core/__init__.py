"""Pure-Python numerical core of the DP simulator (imports no rclpy).

Fossen's notation throughout: eta = [north, east, psi] in NED (m, m, rad),
nu = [u, v, r] in body FRD (m/s, m/s, rad/s), tau = [X, Y, N] (N, N, N*m).
"""

__version__ = "0.1.0"
