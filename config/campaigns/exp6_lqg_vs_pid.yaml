# Example campaign (docs/campaigns.md): the LQG and the PID controller on the same 20 exp6
# storms, each with its own controller file (paired, not crossed: 2 x 20 cases);
# `dp-campaign config/campaigns/exp6_lqg_vs_pid.yaml --out runs/lqg_vs_pid`.
campaign:
  name: exp6_lqg_vs_pid
  scenario: ../scenarios/exp6_full_environment_noise.yaml
  duration: {value: 900, unit: s, source: "300 s warm-up + 600 s of hold"}
  seeds: {from: 1, to: 20}
  grid:
    controller_type: {values: [lqg, pid]}
    files.controller:
      values: [../controller/lqg.yaml, ../controller/pid.yaml]
      with: controller_type
      source: "each controller with its own tuning file"
  metrics: [horizontal_max_m, horizontal_p95_m, heading_max_deg, peak_fraction]
