# exp6 with the forward azimuth stuck at its angle for the rest of the run (issue 11; dp_core.faults). Same file for dp-batch and the node graph.
scenario:
  base: ../exp6_full_environment_noise.yaml
  name: exp6_thruster_fwd_stuck
  description: "exp6 with the forward azimuth stuck at its angle for the rest of the run"
  duration: {value: 900.0, unit: s}
  faults:
    - {kind: thruster_failure, start: {value: 500.0, unit: s}, thruster: azimuth_fwd, mode: stuck_angle}
