# exp6 with a one-sample 180 deg heading spike (issue 11; dp_core.faults). Same file for dp-batch and the node graph.
scenario:
  base: ../exp6_full_environment_noise.yaml
  name: exp6_heading_spike
  description: "exp6 with a one-sample 180 deg heading spike"
  duration: {value: 900.0, unit: s}
  faults:
    - {kind: heading_spike, start: {value: 500.0, unit: s}, value: {value: 180.0, unit: deg}}
