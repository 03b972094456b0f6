# Two equal azimuth thrusters on the centreline of the MSS supply vessel
# (thesis section 2.3, eq. 26-27).  Loaded by dp_core.thrusters.load_thrusters.
#
# Lever arms are measured from the body origin the equations of motion are
# written about: midships, Lpp/2 = 41.4 m forward of the aft perpendicular (AP)
# of the 82.8 m vessel; the CG is 5.39 m aft of it (x_g = -5.39 m).  From the CG
# the arms below are -29.61 m (aft) and +35.39 m (forward).  Either way
# |l_x1| != |l_x2|, so a side force couples sway and yaw (eq. 26) while surge,
# with both units on the centreline (l_y = 0), produces no yaw moment.
thrusters:
  azimuth_aft:
    l_x:
      value: -35.0
      unit: m
      source: >-
        estimate: stern azimuth under the transom, propeller centre about 6.4 m
        (0.077 Lpp) forward of the AP, i.e. 41.4 - 6.4 m aft of midships
    l_y: {value: 0.0, unit: m, source: "thesis section 1.2 and 2.3: both azimuths on the centreline"}
    max_thrust:
      value: 8.5e5
      unit: N
      source: >-
        tuned (issue: the thesis full-environment experiment, fig. 21-22, 2 kn current,
        13 ft waves, 60 kn wind, runs near maximum thrust): batch exp5 peaks at 0.83 of
        this with the shipped controller (0.84 as the node graph), exp6 at 0.88-1.00 over
        seeds 1-12. Chosen when the exp5 peak was 0.90 (1.00, with 0.9 % of the time
        saturated, at 700 kN; 0.77 at 1000 kN), before the wave drift was kept to small
        difference frequencies, whose smaller peaks brought it to 0.83. About the bollard thrust of a ~5.5 MW ducted azimuth
        (~150 N/kW), large for an 83 m vessel: the 60 kn storm of the thesis is at the
        edge of what such a vessel holds
  azimuth_fwd:
    l_x:
      value: 30.0
      unit: m
      source: >-
        estimate: retractable forward azimuth about 0.86 Lpp forward of the AP
        (71.4 m), aft of the bulb where the hull is deep enough, i.e. 30 m
        forward of midships
    l_y: {value: 0.0, unit: m, source: "thesis section 1.2 and 2.3: both azimuths on the centreline"}
    max_thrust:
      value: 8.5e5
      unit: N
      source: >-
        thesis section 2.3: the two thrusters are the same size; same estimate and
        tuning note as azimuth_aft
  max_thrust_rate:
    value: 0.1
    unit: 1/s
    source: >-
      estimate: about 10 s from zero to full thrust, typical of large azimuths
      whose propeller speed or pitch is ramped by the drive
  max_slew_rate:
    value: 12.0
    unit: deg/s
    source: "estimate: 2 rpm steering speed, typical of large azimuth thrusters"
  # Thruster biasing (dp_core.allocation): an opposing pair of surge forces, aft unit
  # forward and forward unit aft, added through the allocation's null space.
  allocation_bias:
    value: 0.2
    unit: "1"
    source: >-
      tuned in batch sweeps of exp2/exp5/exp6 (bias 0-0.4, with the command filter of
      config/controller/lqg.yaml): the lightly loaded aft azimuth (mean 0.29 of full
      thrust in exp6) turned with the sensor noise in the demanded sway force; with
      0.2 (140 kN a unit at zero demand, then with 700 kN units) the exp6 > 0.2 Hz
      angle-command RMS was 0.72-0.88 deg on seeds 1-6 (1.5 deg without bias); 0.1
      gave 1.4 deg, 0.4 1.1 deg with the earlier filter; with 850 kN units, the
      wave-frequency motion model and the wind feed-forward it is 0.60-0.85 deg on
      seeds 1-12. It costs thrust, not capacity: the feasible forces are the same
