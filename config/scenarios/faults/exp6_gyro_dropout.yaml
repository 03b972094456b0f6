# exp6 with a 60 s gyro dropout (issue 11; dp_core.faults). Same file for dp-batch and the node graph.
scenario:
  base: ../exp6_full_environment_noise.yaml
  name: exp6_gyro_dropout
  description: "exp6 with a 60 s gyro dropout"
  duration: {value: 900.0, unit: s}
  faults:
    - {kind: gyro_dropout, start: {value: 500.0, unit: s}, duration: {value: 60.0, unit: s}}
