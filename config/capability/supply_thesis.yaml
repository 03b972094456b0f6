# DP capability of the MSS supply vessel with the thesis-reproduction azimuths (2 x 850 kN, config/thrusters/azimuths.yaml).
# dp-capability config/capability/supply_thesis.yaml --out results/capability/thesis
capability:
  name: supply_thesis
  files:
    vessel: ../vessel/supply.yaml
    thrusters: ../thrusters/azimuths.yaml
    environments: beaufort_dnv_st_0111.yaml
    controller: ../controller/lqg.yaml
    sensors: ../sensors/pb200.yaml
  waves:   # the supply vessel's ShipX loads and motion RAOs (its wave_loads), named here
    model: shipx
    shipx_file: ../vessel/supply_shipx.npz
    first_order_motion: rao
    mean_drift: full_spectrum   # the spectral integral, as Level 1; the components give the slow drift
  wind_vessel_type: offshore_supply
  current_load: vessel   # vessel: the simulator's eq. 20 current load (as Level 3); drag: cross-flow drag only
  heading: {value: 0.0, unit: deg, source: "vessel heads north; directions are relative to the bow"}
  directions:
    start: {value: 0.0, unit: deg}
    stop: {value: 350.0, unit: deg}
    step: {value: 10.0, unit: deg, source: "DNV-ST-0111 Level 1: 10 deg steps"}
  cases: [intact, azimuth_aft_failed, azimuth_fwd_failed]
  thesis_check: ../scenarios/exp5_full_environment.yaml   # the thesis's 60 kn storm with these thrusters
  level3:
    enabled: true
    seeds: [1, 2, 3, 4, 5]
    duration: {value: 900.0, unit: s, source: "120 s ramp + 180 s settling + 600 s assessed"}
    warmup: {value: 300.0, unit: s}
    footprint_position: {value: 5.0, unit: m, source: "issue 13 default footprint"}
    footprint_heading: {value: 3.0, unit: deg, source: "issue 13 default footprint"}
    wind_fractions: [1.0, 0.85, 0.7, 0.55, 0.4]
    # Thruster-failure transient: the azimuth fails once the vessel has settled (the end of the
    # warm-up the hold search uses), then the window in which it must recover.
    failure_time: {value: 300.0, unit: s, source: "= warmup: the vessel settled in the environment"}
    transient_window: {value: 300.0, unit: s, source: "failure detection (2 s) + turn and settle: 2-3 DP periods of 1-2 min (recoveries seen: 120-130 s)"}
    transient_seeds: [1, 2]
    transient_loss: {value: 20.0, unit: m, source: "single-failure goal of the thruster-failure work (docs/decisions.md): beyond it the run counts as lost and stops"}
    workers: 2
    # The PB200 GPS (3 m) and heading (2 deg) noise alone takes the LQG loop past a 5 m / 3 deg
    # footprint in calm water (exp6: 8.8 m, 3.8 deg), so Level 3 measures the vessel and its
    # control with exact position and heading, as capability studies assume a DP-grade reference.
    sensor_noise: false
