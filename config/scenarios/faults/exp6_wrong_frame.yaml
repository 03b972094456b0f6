# exp6 with heading messages in a wrong frame for 10 s (issue 11; dp_core.faults). Same file for dp-batch and the node graph.
scenario:
  base: ../exp6_full_environment_noise.yaml
  name: exp6_wrong_frame
  description: "exp6 with heading messages in a wrong frame for 10 s"
  duration: {value: 900.0, unit: s}
  faults:
    - {kind: wrong_frame, topic: /dp/sensors/gyro/imu, start: {value: 500.0, unit: s}, duration: {value: 10.0, unit: s}}
