# LQG dynamic-positioning controller (thesis chapter 3, eq. 28-38), loaded by
# dp_core.lqg.load_lqg.  The regulator acts on the body-frame ("vessel-parallel")
# error e_b = R(psi)^T (eta - eta_d), so the weights below are per body DOF.
#
# Regulator weights by Bryson's rule (thesis eq. 31: Q = Cz'Cz, R = Dzu'Dzu):
#   Q  = diag(1/max_error^2, 1/max_velocity^2)      on [e_surge, e_sway, e_yaw, u, v, r]
#   R  = diag(1/max_force^2)                        on [X, Y, N]
#   Qi = diag(1/(max_error * integral_time)^2)      on the integral of e_b (eq. 36)
# With these numbers the discrete closed loop (M, D of config/vessel/supply.yaml)
# has surge/sway poles at |s| = 0.093-0.105 rad/s (natural periods 60-68 s,
# damping ratio 0.75), yaw at 0.26 rad/s (damping 0.8), and three integral poles
# at 1/integral_time; the DP band stays well below the 0.5-1 rad/s of the waves.
dt:
  value: 0.1
  unit: s
  source: "thesis experiments: fixed 10 Hz control rate, the gyro rate"
integral: true       # eq. 35-38; false reproduces thesis fig. 17 (offset in a current)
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

# First-order low-pass 1/(T s + 1) on each DOF of the demanded force tau_d
# (dp_core.lqg, LQGParams.command_filter_time).  The estimator passes GPS/gyro
# noise and first-order wave motion into nu_hat; a DP controller must not answer
# them (Fossen 2011 ch. 11-12).  Corners 1/T = 0.5-1 rad/s: above the regulator's
# 0.09-0.19 rad/s, below the 0.2 Hz = 1.26 rad/s of the command-smoothness figure.
# The regulator is designed without the filter (it is not in the LQR model).
command_filter:
  time_constant:
    surge:
      value: 3.0
      unit: s
      source: >-
        re-tuned with the reference filter, the rate of turn and the stiffer regulator
        below: 3 s brings the exp6 > 0.2 Hz angle-command RMS from 0.94 to 0.71 deg (seed 6)
        with the hold maxima unchanged within 0.2 m. Earlier, in batch sweeps of
        exp2/exp5/exp6 over (surge, sway, yaw) time constants 0-5 s: with (2, 1, 2) s the exp6 > 0.2 Hz command RMS drops from
        0.016 to 0.006 (fraction) and 3.6 to 1.3 deg (angle), exp5/exp6 hold errors
        unchanged within 1 %, exp2 overshoot 1.8 m / 2.4 deg (was 3.8 m / 4.6 deg)
    sway:
      value: 3.0
      unit: s
      source: >-
        as surge (3 s, with the reference filter exp2's overshoot no longer limits it);
        before: re-tuned with the wave-frequency states and the thruster bias
        (config/thrusters/azimuths.yaml allocation_bias 0.2): (2, 2, 3) s gives an
        exp6 > 0.2 Hz angle-command RMS of 0.88 deg (1.15 deg with sway 1 s) and exp2
        overshoot 0.69 m / 0.67 deg; (2, 2, 2) s raised the exp2 heading overshoot to
        9.2 deg through the sway-yaw coupled lag, a slower yaw filter removes it
    yaw:
      value: 3.0
      unit: s
      source: "tuned in the same sweeps: (2, 2, 3) s; the 2 deg gyro noise dominates the yaw moment command"

# Wind feed-forward (dp_core.feedforward): the wind load computed from the anemometer's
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

# Set-point reference filter (dp_core.reference, Fossen 2011 sec. 10.2.1): a new set
# point, or an offset start, becomes a smooth critically damped trajectory that the
# regulator follows, so the regulator can be stiff against disturbances without the
# step response overshooting through the azimuths' slew and thrust-rate limits.
reference_filter:
  omega:
    surge:
      value: 0.05
      unit: rad/s
      source: "choice: about half the position loop's |s| (~0.1 rad/s); a 10 m step takes ~2 min"
    sway: {value: 0.05, unit: rad/s, source: "choice: as surge"}
    yaw:
      value: 0.08
      unit: rad/s
      source: "choice: under half the yaw loop's |s|; a 10 deg step takes ~80 s"
  zeta:
    surge: {value: 1.0, unit: "1", source: "choice: critical damping, the reference does not overshoot"}
    sway: {value: 1.0, unit: "1", source: "choice: as surge"}
    yaw: {value: 1.0, unit: "1", source: "choice: as surge"}

regulator:
  max_error:
    surge:
      value: 2.5
      unit: m
      source: >-
        tuned: a quarter of the 10 m hold limit of exp5/exp6; batch sweeps of exp2/exp5 and
        exp6 seeds 1, 4, 6, 7, 12 (3 m before the reference filter, which kept exp2's
        overshoot in check, and the band-limited wave drift): exp6 seed 6 max 9.4 -> 8.8 m
    sway: {value: 2.5, unit: m, source: "tuned with surge (round footprint)"}
    yaw:
      value: 1.5
      unit: deg
      source: >-
        tuned in the same sweeps: with the rate of turn in the filter the yaw loop can be
        stiff (3 deg before); 2 deg left exp6 seed 7 at 5.1 deg, 1.5 deg gives 4.8 deg
  max_velocity:
    surge:
      value: 0.5
      unit: m/s
      source: >-
        choice: ~1 kn, the drift speed at which a DP operator would intervene; a
        softer weight than the position so the loop is damped but not sluggish
    sway: {value: 0.5, unit: m/s, source: "choice: same as surge"}
    yaw:
      value: 0.5
      unit: deg/s
      source: "choice: 30 deg/min, a slow, comfortable turn rate for a supply vessel on DP"
  max_force:
    surge:
      value: 200.0
      unit: kN
      source: >-
        choice: the share of thrust the regulator may spend on a max_error
        deviation: ~12 % of the 2 x 850 kN of config/thrusters/azimuths.yaml, the
        rest is left for the mean environment, which the feed-forward and the
        integral supply
    sway: {value: 200.0, unit: kN, source: "choice: same share as surge (azimuths give full side force)"}
    yaw:
      value: 7000.0
      unit: kN*m
      source: "choice: the 200 kN side force at the aft azimuth's 35 m arm (config/thrusters/azimuths.yaml)"
  integral_time:
    surge:
      value: 60.0
      unit: s
      source: >-
        choice: the integrated error max_error * 60 s counts as much as max_error;
        integral poles at 1/60 s, slower than the position loop (|s| ~ 0.09 rad/s)
        so they add little overshoot, fast enough to remove a current offset in minutes
    sway: {value: 60.0, unit: s, source: "choice: same as surge"}
    yaw: {value: 60.0, unit: s, source: "choice: same as surge"}

# The Kalman estimator (noise model, wave filtering, start-up, rate of turn) is shared
# with the PID: config/controller/estimator.yaml.
estimator_file: estimator.yaml
