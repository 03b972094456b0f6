# Baseline nonlinear MIMO PID DP controller (Fossen 2011, "Handbook of Marine
# Craft Hydrodynamics and Motion Control", section 12.2), loaded by
# dp_core.pid.load_pid.  Pole placement on the mass-damper model of
# config/vessel/supply.yaml:
#   omega_n = omega_b / sqrt(1 - 2 zeta^2 + sqrt(4 zeta^4 - 4 zeta^2 + 2))
#   Kp = M Omega_n^2,  Kd = 2 M Z Omega_n - D,  Ki = Kp / T_i
# How the bandwidth was chosen: the same closed-loop speed as the shipped LQG
# (config/controller/lqg.yaml: surge/sway poles at |s| = 0.085-0.096 rad/s, yaw
# 0.19 rad/s), so that a comparison of the two shows the control law and not a
# different tuning; that is also the usual DP band, natural periods of 60-70 s
# in surge/sway, well below the 0.5-1 rad/s of the waves (first-order wave
# motion must not be fought) and far enough above the ~0.01 rad/s integral.
# omega_b = 0.08 rad/s with zeta = 0.8 gives omega_n = 0.092 rad/s; yaw
# omega_b = 0.15 rad/s gives 0.172 rad/s.
dt:
  value: 0.1
  unit: s
  source: "thesis experiments: fixed 10 Hz control rate, the same as the LQG"
integral: true
anti_windup: true    # conditional integration while the allocation saturates

# Limit of the heading error the law acts on (dp_core.observer, shared by lqg.yaml and
# pid.yaml so the comparison stays fair).  Beyond it the yaw demand saturates the two
# azimuths, whose 180 deg slews (12 deg/s) under saturation sustained a growing yaw
# oscillation after a 60 s gyro outage (docs/decisions.md, 2026-12-20).
heading_error_limit:
  value: 5.0
  unit: deg
  source: >-
    choice: at 5 deg the LQG's proportional yaw moment is 25 MN*m, under half of the
    55 MN*m the two 850 kN units give with their -35 / +30 m lever arms
    (config/thrusters/azimuths.yaml); 8 deg still limit-cycled (exp6 gyro-outage sweep)

# Limit of the yaw moment of the law's feedback, its integral (the mean load) excluded
# (dp_core.observer, shared by lqg.yaml and pid.yaml).  Beyond 25-30 MN*m (one 850 kN unit
# on its arm) the two azimuths make the moment only as a couple, pushing opposite ways, so
# each reversal of a larger demand turns both through 180 deg (15 s at 12 deg/s); with the
# gyro out at start-up the lag sustained a +-20 deg yaw oscillation (docs/decisions.md,
# 2026-12-21).
yaw_moment_limit:
  value: 25000.0
  unit: kN*m
  source: >-
    choice: under half of the 55 MN*m couple of the two 850 kN units (-35 / +30 m arms,
    config/thrusters/azimuths.yaml); 25 and 35 MN*m both held the exp6 gyro-late tuning
    seeds (2001-2008, 4242, 7, 11; two of them limit-cycled without it)

# Wind feed-forward (dp_core.feedforward), the same as the LQG's (config/controller/lqg.yaml),
# so that the comparison of the two is one of the feedback laws: the wind load computed from the anemometer's
# apparent wind (config/sensors/pb200.yaml) with the controller's wind model, low-passed,
# is opposed by the thrusters and taken by the observer as a known force.  The thesis
# names a feed-forward wind component as its first item of further work.
wind_feedforward:
  enabled: true
  gain:
    value: 1.0
    unit: "1"
    source: "choice: oppose the whole estimated wind load (the integral takes the model error)"
  filter_time:
    value: 2.0
    unit: s
    source: >-
      choice: low-pass on the estimated load; passes the gusts (energy at periods of tens of
      seconds) and averages the 2 Hz anemometer noise
  vessel_type: offshore_supply   # Blendermann row of the controller's wind model (as the environment's)
  centroid_ratio:
    value: 0.1
    unit: "1"
    source: "estimate: same windage centroid as the environment model (dp_core.environment.wind)"

pid:
  bandwidth:
    surge:
      value: 0.08
      unit: rad/s
      source: "choice: matches the LQG surge/sway closed-loop speed (see header), omega_n = 0.092 rad/s"
    sway: {value: 0.08, unit: rad/s, source: "choice: as surge"}
    yaw:
      value: 0.15
      unit: rad/s
      source: "choice: matches the LQG yaw closed-loop speed (0.19 rad/s), omega_n = 0.172 rad/s"
  zeta:
    surge: {value: 0.8, unit: "1", source: "choice: Fossen 2011 12.2 suggests 0.8-1.0; 0.8 for a small overshoot"}
    sway: {value: 0.8, unit: "1", source: "choice: as surge"}
    yaw: {value: 0.8, unit: "1", source: "choice: as surge"}
  integral_time:
    surge:
      value: 109.0
      unit: s
      source: "Fossen 2011 12.2 rule of thumb 1/T_i = omega_n / 10, omega_n = 0.092 rad/s"
    sway: {value: 109.0, unit: s, source: "Fossen 2011 12.2 rule 1/T_i = omega_n / 10, as surge"}
    yaw:
      value: 58.0
      unit: s
      source: "Fossen 2011 12.2 rule 1/T_i = omega_n / 10, omega_n = 0.172 rad/s"

reference_filter:
  # Third-order filter (Fossen 2011, 10.2.1): low-pass in cascade with a
  # mass-damper-spring, critically damped so the reference does not overshoot;
  # slower than the loop so that the vessel can follow it without saturating.
  omega:
    surge:
      value: 0.05
      unit: rad/s
      source: "choice: about half the loop omega_n (0.092 rad/s); a 10 m step takes ~2 min"
    sway: {value: 0.05, unit: rad/s, source: "choice: as surge"}
    yaw:
      value: 0.08
      unit: rad/s
      source: "choice: about half the yaw loop omega_n (0.172 rad/s)"
  zeta:
    surge: {value: 1.0, unit: "1", source: "choice: critical damping, no overshoot of the reference"}
    sway: {value: 1.0, unit: "1", source: "choice: as surge"}
    yaw: {value: 1.0, unit: "1", source: "choice: as surge"}

# The same Kalman estimator as the LQG's, from one file: config/controller/estimator.yaml.
estimator_file: estimator.yaml

# The same command low-pass as the LQG's (config/controller/lqg.yaml: 1/(T s + 1) on
# each DOF of tau_d), so that the two controllers differ only in their control law.
command_filter:
  time_constant:
    surge: {value: 3.0, unit: s, source: "as config/controller/lqg.yaml (same filter for both laws)"}
    sway: {value: 3.0, unit: s, source: "as config/controller/lqg.yaml"}
    yaw: {value: 3.0, unit: s, source: "as config/controller/lqg.yaml"}
