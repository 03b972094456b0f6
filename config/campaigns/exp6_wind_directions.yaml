# Example campaign (docs/campaigns.md): experiment 6 with the wind turned away from the
# collinear case, 20 seeds per direction; `dp-campaign config/campaigns/exp6_wind_directions.yaml --out runs/wind`.
campaign:
  name: exp6_wind_directions
  scenario: ../scenarios/exp6_full_environment_noise.yaml
  duration: {value: 900, unit: s, source: "300 s warm-up + 600 s of hold"}
  seeds: {from: 1, to: 20}
  grid:
    environment.wind.direction_from:
      values: [0, 45, 90, 135]
      unit: deg
      source: "head, collinear with waves and current (the scenario's 45), beam, stern quarter"
  metrics: [horizontal_max_m, horizontal_p95_m, heading_max_deg, peak_fraction]
