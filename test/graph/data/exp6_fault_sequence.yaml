# exp6 with three faults in a row, for the node-graph fault tests (test_graph_faults.py):
# a one-sample 180 deg heading spike, a 60 s gyro dropout, then the aft azimuth failing.
# The same file runs in the batch simulator (dp-batch) and in the node graph.
scenario:
  base: ../../../config/scenarios/exp6_full_environment_noise.yaml
  name: exp6_fault_sequence
  description: "exp6: heading spike at 250 s, gyro dropout 300-360 s, aft azimuth fails at 420 s"
  duration: {value: 540.0, unit: s}
  faults:
    - {kind: heading_spike, start: {value: 250.0, unit: s}, value: {value: 180.0, unit: deg}}
    - {kind: gyro_dropout, start: {value: 300.0, unit: s}, duration: {value: 60.0, unit: s}}
    - {kind: thruster_failure, start: {value: 420.0, unit: s}, thruster: azimuth_aft, mode: zero_thrust}
