# Experiment 5 with the ShipX (Veres) wave loads of the MSS supply vessel instead of the
# parametric hull: first-order force RAOs, mean and slowly varying drift from
# ../vessel/supply_shipx.npz (docs/data-sources.md), and the first-order motion from its
# motion RAOs: the supply vessel's default (../vessel/supply.yaml wave_loads), named
# here. The thesis experiments keep the parametric loads: with these exp6 (seed 6)
# exceeds the 10 m hold bound (docs/decisions.md, 2026-12-15 and 2026-12-20).
# Thesis experiment 5 (fig. 21-22): full environment, 2 kn current, 4 m (13 ft) waves,
# 60 kn wind, collinear from the starboard bow quarter; perfect sensors.
# The vessel holds position with the thrusters near maximum.
scenario:
  name: exp5_full_environment_shipx
  description: "2 kn current, Hs 4 m waves, 60 kn wind, no sensor noise"
  thesis: "fig. 21-22: holds, thrusters near maximum"
  duration: {value: 2100.0, unit: s}
  dt: {value: 0.05, unit: s}
  seed: 5
  plant: nonlinear
  controller_type: lqg
  files:
    vessel: ../vessel/supply.yaml
    thrusters: ../thrusters/azimuths.yaml
    sensors: ../sensors/pb200.yaml
    controller: ../controller/lqg.yaml
  sensor_noise: false
  integral: true
  initial:
    north: {value: 0.0, unit: m}
    east: {value: 0.0, unit: m}
    heading: {value: 0.0, unit: deg}
  setpoint:
    north: {value: 0.0, unit: m}
    east: {value: 0.0, unit: m}
    heading: {value: 0.0, unit: deg}
  environment:
    ramp: {value: 120.0, unit: s, source: "start-up: environment switched on smoothly over 120 s (inside the warm-up)"}
    current:
      speed: {value: 2.0, unit: kn, source: "thesis fig. 21: 2 kn current"}
      direction_to:
        value: 225.0
        unit: deg
        source: "thesis 3.3: worst case 45 deg off broadside; flows from the starboard bow quarter (045 deg) of the north-facing vessel"
    wind:
      mean_speed: {value: 60.0, unit: kn, source: "thesis fig. 21: 60 kn (storm) wind"}
      direction_from: {value: 45.0, unit: deg, source: "collinear with current and waves (a project choice)"}
      spectrum: harris
      gusts: true
    waves:
      hs: {value: 4.0, unit: m, source: "thesis fig. 21: 13 ft (4 m) waves, sea state 6"}
      tp: {value: 10.0, unit: s, source: "estimate: typical peak period of a fully developed Hs 4 m wind sea (DNV-RP-C205 scatter)"}
      gamma: 3.3
      direction_from: {value: 45.0, unit: deg, source: "collinear with wind and current"}
      spreading: 2
      model: shipx  # ShipX tables instead of the parametric hull
      shipx_file: ../vessel/supply_shipx.npz
      first_order_motion: rao  # the wave-frequency motion from ShipX's motion RAOs
      mean_drift: full_spectrum  # the mean drift as the spectral integral (slow drift from the components)
  evaluation:
    warmup: {value: 300.0, unit: s}
