# Waterline shape and stern reflection of the parametric wave-drift model
# (dp_core.environment.wave_loads.HullShape), selected by `waves: {model: parametric_hull,
# hull_file: ../vessel/supply_wave_hull.yaml}`.  Main dimensions, C_B come from the vessel file.
#
# How the numbers were set: a grid search (5 x 3 x 4 x 3 x 3 x 6 values of the six
# parameters below) on ONE vessel and ONE sea state, the MSS supply vessel's ShipX mean
# drift (config/vessel/supply_shipx.npz) in Hs 4 m / Tp 10 s / gamma 3.3 long-crested seas
# from 0, 45, ..., 315 deg, scored by the rows of tools/fidelity.py within 30 %; checked,
# not fitted, at Tp 8 s and 12 s (docs/decisions.md 2026-12-20).  They are not per-heading
# values.  For another vessel set them from its lines plan: entrance and run lengths of
# the design waterline, transom breadth, and the transom immersion relative to the draft
# as a guide to stern_reflection.
hull:
  entrance_length: {value: 16.0, unit: m, source: "grid fit to ShipX (supply vessel), Tp 10 s; half-angle atan(B/2/L_e) = 31 deg, inside the 20-35 deg of supply-vessel bows"}
  entrance_exponent: {value: 1.0, unit: "1", source: "grid fit (1 = straight wedge entrance)"}
  run_length: {value: 45.0, unit: m, source: "grid fit to ShipX, Tp 10 s (the largest value of the grid: aft 54 % of Lpp)"}
  run_exponent: {value: 1.5, unit: "1", source: "grid fit to ShipX, Tp 10 s"}
  transom_ratio: {value: 0.85, unit: "1", source: "grid fit to ShipX, Tp 10 s (supply vessels: transom near full beam)"}
  stern_reflection: {value: 0.75, unit: "1", source: "grid fit to ShipX, Tp 10 s (shallow run and transom reflect less, Ursell 1947)"}
