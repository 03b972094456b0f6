# Thesis experiment 2 (fig. 16): the same controller on the NONLINEAR model (eq. 20),
# offset start, no disturbances, no noise: overshoot below 5 m and 5 deg.
scenario:
  name: exp2_nonlinear_offset
  description: "nonlinear model, offset start, no disturbances"
  thesis: "fig. 16: overshoot < 5 m and < 5 deg"
  duration: {value: 600.0, unit: s}
  dt: {value: 0.05, unit: s}
  seed: 2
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
    north: {value: 10.0, unit: m, source: "offset start, thesis fig. 15-16 (offset size not stated there)"}
    east: {value: 10.0, unit: m, source: "offset start"}
    heading: {value: 10.0, unit: deg, source: "offset start"}
  setpoint:
    north: {value: 0.0, unit: m}
    east: {value: 0.0, unit: m}
    heading: {value: 0.0, unit: deg}
  environment: {}
  evaluation:
    warmup: {value: 0.0, unit: s}
