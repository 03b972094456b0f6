# exp6 with a GPS frozen for 60 s (issue 11; dp_core.faults). Same file for dp-batch and the node graph.
scenario:
  base: ../exp6_full_environment_noise.yaml
  name: exp6_gps_freeze
  description: "exp6 with a GPS frozen for 60 s"
  duration: {value: 900.0, unit: s}
  faults:
    - {kind: gps_freeze, start: {value: 500.0, unit: s}, duration: {value: 60.0, unit: s}}
