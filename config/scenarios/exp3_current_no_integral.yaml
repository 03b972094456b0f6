# Thesis experiment 3 (fig. 17): constant 2 kn current 45 deg off broadside, LQG WITHOUT
# integral action: the vessel settles at a non-zero offset.
scenario:
  name: exp3_current_no_integral
  description: "2 kn current 45 deg off broadside, no integral"
  thesis: "fig. 17: settles at a non-zero offset"
  duration: {value: 1200.0, unit: s}
  dt: {value: 0.05, unit: s}
  seed: 3
  plant: nonlinear
  controller_type: lqg
  files:
    vessel: ../vessel/supply.yaml
    thrusters: ../thrusters/azimuths.yaml
    sensors: ../sensors/pb200.yaml
    controller: ../controller/lqg.yaml
  sensor_noise: false
  integral: false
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
  evaluation:
    warmup: {value: 900.0, unit: s}
