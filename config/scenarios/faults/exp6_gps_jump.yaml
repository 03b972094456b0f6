# exp6 with a 50 m GPS jump for 10 s (issue 11; dp_core.faults). Same file for dp-batch and the node graph.
scenario:
  base: ../exp6_full_environment_noise.yaml
  name: exp6_gps_jump
  description: "exp6 with a 50 m GPS jump for 10 s"
  duration: {value: 900.0, unit: s}
  faults:
    - {kind: gps_jump, start: {value: 500.0, unit: s}, duration: {value: 10.0, unit: s}, north: {value: 50.0, unit: m}, east: {value: 0.0, unit: m}}
