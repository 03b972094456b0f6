# Default vessel: the MSS "GNC Supply1" offshore supply vessel, 3 DOF.
#
# Hydrodynamic data: Marine Systems Simulator (MSS, T. I. Fossen and T. Perez, MIT licence),
# HYDRO/vessels_shipx/supply/supply.mat, computed with ShipX (Veres).  The 3-DOF matrices are
# the rows/columns surge, sway, yaw = MSS DOFs 1, 2, 6 of the 6x6 MSS matrices; "A(w_min)" etc.
# mean the first frequency of vessel.freqs, w_min = 0.10472 rad/s.  dp_core.mss.load_mss_vessel
# reproduces M_RB, M_A and D from a supply.mat (test/unit/test_mss.py checks to 1e-6).
#
# Body frame: origin at Lpp/2 (midships) on the centreline, x forward, y starboard, z down
# (the MSS/ShipX origin); the CG is 5.386 m aft of it.  Thruster positions must be given
# relative to this origin.
#
# Matrices use unit "SI": per DOF pair kg, kg*m, kg*m^2 (inertia) and N*s/m, N*s, N*m*s (damping).
#
# Linear damping check (eq. 16: T = (m + A) / D per DOF):
#   T_surge = (m + A11) / D11 = 7.208e6 / 1.2987e5  = 55.5 s
#   T_sway  = (m + A22) / D22 = 9.179e6 / 8.2783e4  = 110.9 s
#   T_yaw   = (Iz + A66) / D66 = 4.067e9 / 1.8317e8 = 22.2 s
#   (eigen time constants of M^-1 D: 55.5 s, 112.1 s, 21.0 s; sway and yaw couple through M).
# The potential (radiation) damping B(w_min) is negligible at this low frequency (35 N*s/m in
# surge against 1.3e5 viscous): D is practically the MSS viscous damping Bv, which MSS's
# viscous.m builds as Bv_ii(w) = (MRB_ii + A_ii(w_min)) / T_i * exp(-w) with its default
# T_i = 50, 100, 20 s (checked: the supply.mat values match this to machine precision), so the
# time constants above are those defaults times exp(w_min) = 1.11.  They are in the range
# of the thesis' eq. 16 approach and plausible for DP (slow surge/sway, quicker yaw); all
# terms are non-zero and kept as they are, including the small sway-yaw coupling from B.

vessel:
  name: "MSS GNC Supply1 (ShipX), 3-DOF"

  lpp: {value: 82.8, unit: m, source: "MSS supply.mat vessel.main.Lpp"}
  loa:
    value: 88.0
    unit: m
    source: >-
      estimate: Lpp plus bow overhang (raked stem, ~3 m) and stern aft of the aft perpendicular
      (~2 m), Loa/Lpp = 1.063; the thesis describes its vessel as ~90 m
  beam: {value: 19.2, unit: m, source: "MSS supply.mat vessel.main.B"}
  draft: {value: 6.0, unit: m, source: "MSS supply.mat vessel.main.T"}
  mass: {value: 6362208.5, unit: kg, source: "MSS supply.mat vessel.main.m (= rho * nabla = 1025 * 6207.03 m^3)"}
  x_g:
    value: -5.38592
    unit: m
    source: "MSS supply.mat vessel.main.CG(1): CG 5.386 m aft of the origin at Lpp/2"
  rho_water: {value: 1025.0, unit: kg/m^3, source: "MSS supply.mat vessel.main.rho; standard sea water"}

  M_RB:
    # [[m, 0, 0], [0, m, m x_g], [0, m x_g, Iz]]; Iz about the origin = m k66^2 + m x_g^2
    # with k66 = 20.7 m (vessel.main.k66).
    value:
      - [6362208.5, 0.0, 0.0]
      - [0.0, 6362208.5, -34266343.46]
      - [0.0, -34266343.46, 2910698771.0]
    unit: SI
    source: "MSS supply.mat vessel.MRB, rows/columns 1, 2, 6"
  M_A:
    value:
      - [846253.1757, 0.0, 0.0]
      - [0.0, 2816921.5, -6325379.719]
      - [0.0, -6325379.719, 1156498348.0]
    unit: SI
    source: "MSS supply.mat vessel.A(:,:,1) (w_min = 0.10472 rad/s), rows/columns 1, 2, 6"
  D:
    value:
      - [129870.8645, 0.0, 0.0]
      - [0.0, 82782.93175, -357.6156154]
      - [0.0, -357.6156154, 183172972.1]
    unit: SI
    source: "MSS supply.mat vessel.B(:,:,1) + vessel.Bv(:,:,1) (w_min), rows/columns 1, 2, 6"

  # First-order (wave-frequency) motion, dp_core.wave_motion: the first-order wave load
  # drives (M_RB + M_A) xi_ddot + D xi_dot = tau_wave1 with the hydrodynamic coefficients
  # at a wave frequency, superposed on the low-frequency model above (Fossen 2011:
  # superposition of wave-frequency and low-frequency motion).  A(w_min) and D(w_min) at wave frequencies would overstate the sway and
  # yaw motion 1.1-1.8 times against ShipX's motion RAOs (test/unit/test_wave_motion.py).
  wave_frequency:
    frequency:
      value: 0.6283185
      unit: rad/s
      source: >-
        MSS supply.mat vessel.freqs(20), the tabulated frequency at the spectral peak of
        the design sea state (Tp = 10 s, config/scenarios/exp5 and exp6)
    M_A:
      value:
        - [1949721.012, 0.0, 0.0]
        - [0.0, 6490033.0, -10789023.94]
        - [0.0, -10789023.94, 2540661510.0]
      unit: SI
      source: "MSS supply.mat vessel.A(:,:,20) (w = 0.628 rad/s), rows/columns 1, 2, 6"
    D:
      value:
        - [518887.7135, 0.0, 0.0]
        - [0.0, 1520171.467, -2698456.649]
        - [0.0, -2698456.649, 484761869.9]
      unit: SI
      source: "MSS supply.mat vessel.B(:,:,20) + vessel.Bv(:,:,20) (w = 0.628 rad/s), rows/columns 1, 2, 6"

  # Cross-flow drag, eq. 13-15 (see dp_core.vessel.Vessel.crossflow_drag for the sign convention).
  area_frontal_submerged:
    value: 115.2
    unit: m^2
    source: "B * T = 19.2 m * 6.0 m (submerged midship section, rectangular approximation)"
  area_lateral_submerged:
    value: 496.8
    unit: m^2
    source: "Lpp * T = 82.8 m * 6.0 m (submerged lateral profile, rectangular approximation)"
  cx_max:
    value: 0.044
    unit: "1"
    source: >-
      estimate from skin friction: ITTC-1957 line C_F = 0.075 / (log10(Rn) - 2)^2 = 0.0022 at
      1 m/s (Rn = 7.0e7, nu = 1.19e-6 m^2/s), form factor 1 + k = 1.25, wetted surface
      S = 1820 m^2 (vessel.main.S): cx = 1.25 * 0.0022 * 1820 / (B T) = 0.044 on A_Fc = B T
  cy_max:
    value: 0.70
    unit: "1"
    source: >-
      Hoerner's 2-D cross-flow drag coefficient of a ship section versus B/(2T) (Hoerner 1965,
      Fluid-Dynamic Drag; digitised by Leite et al. 1998, Applied Ocean Research 20): 0.70 at
      B/(2T) = 1.6; inside the 0.6-1.0 usually quoted for ship hulls in beam flow
  cn_max:
    value: 0.047
    unit: "1"
    source: >-
      estimate from the Munk moment of the same hull: (A22 - A11) u v = rho A_Lc Lpp cn (2 u v)/2
      gives cn = (A22 - A11) / (rho A_Lc Lpp) = 1.97e6 / (1025 * 496.8 * 82.8) = 0.047
      (A from vessel.A at w_min); of the order of published current yaw-moment maxima for ships

  # Windage (eq. 23-24), projected areas above the waterline, no deck cargo.  Estimate for an
  # ~88 m supply vessel with a forward superstructure: freeboard aft ~1.8 m (depth ~7.8 m at
  # T = 6.0 m) plus ~1.2 m bulwark/cargo rail; forecastle deck ~2.6 m higher over the fore ~28 m;
  # accommodation 3 tiers of ~2.8 m over ~22 m length and ~17 m width on the forecastle, a
  # ~14 m long wheelhouse tier on top, masts and exhausts.
  area_frontal_wind:
    value: 310.0
    unit: m^2
    source: >-
      estimate (see comment): hull + bulwark + forecastle 19.2 m * 5.6 m = 108, accommodation
      17 m * 8.4 m = 143, wheelhouse with bridge wings ~16 m * 2.8 m = 45, masts ~15 -> 311 m^2
      (A_F/B^2 = 0.84)
  area_lateral_wind:
    value: 590.0
    unit: m^2
    source: >-
      estimate (see comment): hull + bulwark 88 m * 3.0 m = 264, forecastle 28 m * 2.6 m = 73,
      accommodation 22 m * 8.4 m = 185, wheelhouse 14 m * 2.8 m = 39, masts and exhausts ~30
      -> 591 m^2 (A_L/Loa^2 = 0.076)

  # Wave loads of a scenario for this vessel whose waves: mapping names no model
  # (dp_core.environment.wave_load_choice): the ShipX (Veres) first-order force RAOs and
  # mean and slowly varying drift of this vessel, the compact copy of MSS supply.mat
  # (docs/data-sources.md; MIT licence in LICENSE.supply_shipx). The thesis experiments
  # (exp5, exp6) choose model: parametric, the loads their results were reproduced with.
  # The first-order motion from ShipX's motion RAOs (dp_core.rao_motion: exact against
  # ShipX by construction, roll-yaw coupling included), not from the 3-DOF model driven by
  # the force RAOs (dp_core.wave_motion: beam-sea yaw 3-6x ShipX's, results/fidelity.md).
  # The mean drift as the sea state's spectral integral (dp_core.environment.spectral_drift):
  # the whole spectrum, not only the realised band (short waves drift strongly), and the
  # spreading followed inside the direction bins; the components give the slowly varying
  # drift. The static capability balance integrates the same.
  wave_loads:
    model: shipx
    shipx_file: supply_shipx.npz   # relative to this file
    first_order_motion: rao
    mean_drift: full_spectrum
