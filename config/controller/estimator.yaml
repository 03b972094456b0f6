# Kalman estimator shared by the DP controllers (dp_core.estimator_params.EstimatorParams), named
# by `estimator_file:` in config/controller/lqg.yaml and pid.yaml: the LQG and the PID run
# the same estimator, so that a comparison of the two is one of their control laws.
estimator:
  # Process noise B_w (thesis eq. 30, 32): white force entering like tau,
  # Qn = B diag(process_noise^2) B'.
  process_noise:
    surge:
      value: 3.0e5
      unit: N
      source: >-
        re-tuned to 3e5 with the band-limited wave drift (dp_core.environment.waves), which
        left the > 0.2 Hz command RMS room: exp6 seed 6 max 12.1 -> 9.6 m (with the rate of
        turn). Before: thesis 3.2.2 gives 1e5 (the order of the largest expected disturbance, read as
        N per sqrt(Hz) of white force); raised to 2e5 once the WF states below take the
        first-order wave motion: batch sweeps of exp2/5/6 (5 seeds) gave a faster
        low-frequency estimate in wave-drift groups (exp6 seed 6 max 28 -> 24 m, p95 of
        seeds 1-5 down 1.5-2 m) at the cost of > 0.2 Hz azimuth-angle command RMS
        (1.1-1.4 -> 1.7-2.7 deg); 3e5 lowers the max further (21 m) but doubles that cost
    sway: {value: 3.0e5, unit: N, source: "tuned with surge in the same sweeps"}
    yaw:
      value: 1.0e6
      unit: N*m
      source: >-
        estimate: the thesis' 1e5 N acting 10 m from midships; a larger yaw noise
        makes the 2 deg gyro noise show in the yaw moment command
  # Slowly varying environmental force (random-walk bias states): mean wind,
  # current and wave drift change by about this much over bias_time.
  bias_change:
    surge:
      value: 3.0e4
      unit: N
      source: >-
        estimate: a tenth of a 60 kn beam wind or 2 kn current load (~3e5 N) per
        10 min; larger values follow load changes faster but pass more GPS noise
        to the thrust
    sway: {value: 3.0e4, unit: N, source: "estimate: as surge"}
    yaw:
      value: 1.0e6
      unit: N*m
      source: "estimate: a quarter of the ~4e6 N*m yaw moment of a 60 kn bow-quartering wind per 10 min"
  bias_time:
    value: 600.0
    unit: s
    source: "estimate: 10 min, the time scale of mean wind and current changes (thesis 2.2.3: slowly varying mean)"
  # Wave filtering (dp_core.lqg.WaveModelParams, Fossen 2011 sec. 11.2.2): per DOF a
  # linear 2nd-order wave model K_w s / (s^2 + 2 zeta w0 s + w0^2) whose output adds to
  # the low-frequency position in the measurement, so that the regulator sees the
  # wave-filtered (low-frequency) position and velocity.
  wave_model:
    peak_frequency:
      value: 0.63
      unit: rad/s
      source: >-
        estimate: 2 pi / Tp with Tp = 10 s, the design sea state of exp5/exp6
        (config/scenarios, Hs 4 m); a real DP system adapts it to the measured sea
    damping:
      value: 0.1
      unit: "1"
      source: "Fossen 2011 sec. 11.2.2: relative damping 0.05-0.1 of the linear wave model; 0.3 measured no better"
    motion_std:
      surge:
        value: 0.4
        unit: m
        source: "measured: > 0.05 Hz part of the true surge motion in exp5 (batch, seed 5): 0.38 m RMS"
      sway:
        value: 0.7
        unit: m
        source: "measured: > 0.05 Hz part of the true sway motion in exp5 (batch, seed 5): 0.67 m RMS"
      yaw:
        value: 0.3
        unit: deg
        source: >-
          tuned: the measured > 0.05 Hz yaw motion is 0.94 deg RMS, but 1 deg here lets
          the filter explain low-frequency yaw as wave motion (exp5/exp6 max heading
          error +0.4/+1.0 deg); 0.3 deg keeps the heading loop as without WF states
  # Dead reckoning (dp_core.estimator_params.DeadReckoningParams): when no fix of a reference has
  # been fused for outage_after, the bias components it observes (GPS: surge, sway;
  # heading: yaw) are set to the force balance (low-passed -tau) of the last balance_time.
  dead_reckoning:
    outage_after:
      value: 15.0
      unit: s
      source: >-
        tuned on exp6 seeds 3001-3020 (docs/decisions.md 2026-12-20): shorter gaps are
        bridged better by the filter as it is (10 s GPS jumps within 1 m of the fault-free
        run: 58/60 without the re-anchoring, 54/60 from 3 s on); 120 s dropouts within
        20 m: 25/60 without it, 45/60 from 3 s, 41/60 from 15 s
    balance_time:
      value: 180.0
      unit: s
      source: >-
        tuned on exp6 seeds 3001-3008 (120 s GPS dropout and 10 s GPS jump at 350/550/650 s;
        docs/decisions.md 2026-12-20): a 20 s mean follows the wave-drift groups (median
        46 m off), 120-480 s hold the mean load alike (15-17 m); 180 s is short against
        bias_time, the time scale of mean load changes
  # Measurement noise, Rn = diag(sigma^2) per sample (thesis eq. 32: Rn = Dv Dv').
  measurement_sigma:
    north: {value: 3.0, unit: m, source: "thesis 2.2.4: Airmar PB200 GPS accuracy 3 m, as 1-sigma"}
    east: {value: 3.0, unit: m, source: "thesis 2.2.4: Airmar PB200 GPS accuracy 3 m, as 1-sigma"}
    heading: {value: 2.0, unit: deg, source: "thesis 2.2.4: Airmar PB200 heading accuracy 2 deg, as 1-sigma"}
  # The estimate starts at the mean of the first GPS fixes (and of the headings meanwhile):
  # one 3 m fix would start it, and the set-point reference filter with it, metres off
  # (a 6 m excursion at the start of a graph run of exp6); 10 fixes give 0.95 m.
  initial_fixes: 10
  rate_of_turn_sigma:
    value: 0.1
    unit: deg/s
    source: >-
      config/sensors/pb200.yaml: the PB200's rate of turn; the yaw rate tells the filter
      within a few samples that a yaw moment has changed, where the 2 deg heading noise
      needs tens of seconds
