# Thesis experiment 1 (fig. 15): LQG on the LINEAR model (eq. 28-29), offset start,
# no disturbances, no sensor noise: the vessel returns to the set point.
scenario:
  name: exp1_linear_offset
  description: "linear model, offset start, no disturbances"
  thesis: "fig. 15: returns to zero"
  duration: {value: 600.0, unit: s}
  dt: {value: 0.05, unit: s}
  seed: 1
  plant: linear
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
