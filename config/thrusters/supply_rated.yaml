# Azimuth ratings for the 82.8 m MSS supply vessel as a real vessel of its size would carry
# them (issue 13): one main stern azimuth and one retractable forward azimuth on the
# centreline, at the positions of config/thrusters/azimuths.yaml.  azimuths.yaml stays the
# thesis-reproduction file (850 kN a unit, sized so that the thesis's 60 kn storm of
# exp5/exp6 is held); this file is for capability analyses of a realistic vessel.
#
# Bollard thrust from the drive power by the rule of thumb of the Wärtsilä encyclopedia of
# ship technology, entry "bollard pull": T = (D * P_D)^(2/3) kN (D in m, P_D in kW), times
# k1 = 0.9 (10 % losses) and k2 = 1.2 (nozzle gain, low end of its 1.2-1.4 range):
#   aft: (2.8 * 2200)^(2/3) * 0.9 * 1.2 = 363 kN (0.165 kN/kW)
#   fwd: (2.2 * 1200)^(2/3) * 0.9 * 1.2 = 206 kN (0.172 kN/kW)
# i.e. 2.3-4.1 times less than the thesis file.
thrusters:
  azimuth_aft:
    l_x: {value: -35.0, unit: m, source: "as config/thrusters/azimuths.yaml (stern azimuth, 6.4 m forward of the AP)"}
    l_y: {value: 0.0, unit: m, source: "thesis section 1.2 and 2.3: both azimuths on the centreline"}
    power:
      value: 2200
      unit: kW
      source: >-
        estimate: main stern azimuth of an ~80 m platform supply vessel (such vessels carry
        about 2 x 1.8-2.6 MW of main propulsion; here one unit on the centreline)
    max_thrust:
      value: 363
      unit: kN
      source: "bollard thrust, Wärtsilä rule (header) with D = 2.8 m, P_D = 2200 kW"
  azimuth_fwd:
    l_x: {value: 30.0, unit: m, source: "as config/thrusters/azimuths.yaml (retractable forward azimuth)"}
    l_y: {value: 0.0, unit: m, source: "thesis section 1.2 and 2.3: both azimuths on the centreline"}
    power:
      value: 1200
      unit: kW
      source: "estimate: retractable forward azimuth of an ~80 m supply vessel (typically 0.9-1.5 MW)"
    max_thrust:
      value: 206
      unit: kN
      source: "bollard thrust, Wärtsilä rule (header) with D = 2.2 m, P_D = 1200 kW"
  max_thrust_rate:
    value: 0.1
    unit: 1/s
    source: "estimate: about 10 s from zero to full thrust (speed-controlled electric drive ramp)"
  max_slew_rate:
    value: 12.0
    unit: deg/s
    source: "estimate: 2 rpm steering speed, typical of azimuth thrusters of this size"
  allocation_bias:
    value: 0.2
    unit: "1"
    source: "as config/thrusters/azimuths.yaml (thruster biasing against angle chatter)"
  # Thrust loss of a unit in the other's jet (dp_core.thruster_interaction): the units are
  # 65 m apart: with the other's jet straight on it the aft unit keeps 0.88 of its thrust
  # (forward unit's D = 2.2 m), the forward unit 0.84 (aft unit's D = 2.8 m); 0.97-0.98 at
  # 10 deg off.
  thrust_interaction:
    diameter_aft: {value: 2.8, unit: m, source: "propeller diameter used for the bollard thrust (header)"}
    diameter_fwd: {value: 2.2, unit: m, source: "propeller diameter used for the bollard thrust (header)"}
    sector_half_width:
      value: 10.0
      unit: deg
      source: >-
        where the downstream unit keeps < 97 % of its thrust by the tandem relation
        (dp_core.thruster_interaction); forbidden-sector widths of 10-30 deg are usual practice
