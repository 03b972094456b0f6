# exp6 with a 120 s GPS dropout (issue 11; dp_core.faults). Same file for dp-batch and the node graph.
scenario:
  base: ../exp6_full_environment_noise.yaml
  name: exp6_gps_dropout
  description: "exp6 with a 120 s GPS dropout"
  duration: {value: 900.0, unit: s}
  faults:
    - {kind: gps_dropout, start: {value: 500.0, unit: s}, duration: {value: 120.0, unit: s}}
