# Thesis experiment 4 (fig. 20): the same current WITH integral action (eq. 35-38):
# the vessel returns to the set point.
scenario:
  name: exp4_current_integral
  description: "2 kn current 45 deg off broadside, with integral"
  thesis: "fig. 20: returns to the set point"
  duration: {value: 1200.0, unit: s}
  dt: {value: 0.05, unit: s}
  seed: 4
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
  evaluation:
    warmup: {value: 900.0, unit: s}
