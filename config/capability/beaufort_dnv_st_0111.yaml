# Level 1 environments by Beaufort number (DNV-ST-0111 "Assessment of station keeping
# capability of dynamic positioning vessels", Level 1: co-linear wind, waves and current
# whose magnitudes are tied to the Beaufort number).
#
# Wind: the upper limit of each Beaufort class, 10 m mean speed (WMO Beaufort scale, WMO
# Manual on Marine Meteorological Services, WMO-No. 558). Hs and Tz: the Level 1 wave table
# of DNV-ST-0111 as transcribed for this project (not re-checked against the published
# standard in this session: verify before relying on the numbers). Current: 0.75 m/s from
# Beaufort 3 up, the standard's fixed Level 1 current (same caveat). JONSWAP gamma 3.3,
# Tp = 1.286 Tz (JONSWAP gamma 3.3 spectral-moment ratio, DNV-RP-C205 sec. 3.5.5).
beaufort:
  source_wind: "WMO-No. 558 Beaufort scale, upper limit of each class, 10 m mean"
  source_waves: "DNV-ST-0111 Level 1 environment table (transcribed, see header)"
  source_current: "DNV-ST-0111 Level 1: 0.75 m/s from Beaufort 3 (transcribed, see header)"
  tp_over_tz: {value: 1.286, unit: "1", source: "JONSWAP gamma 3.3: Tp/Tz (DNV-RP-C205 sec. 3.5.5)"}
  gamma: {value: 3.3, unit: "1", source: "DNV-ST-0111 Level 1: JONSWAP gamma 3.3"}
  levels:
    - {number: 1, wind: {value: 1.5, unit: m/s}, hs: {value: 0.1, unit: m}, tz: {value: 3.5, unit: s}, current: {value: 0.25, unit: m/s}}
    - {number: 2, wind: {value: 3.4, unit: m/s}, hs: {value: 0.4, unit: m}, tz: {value: 4.5, unit: s}, current: {value: 0.50, unit: m/s}}
    - {number: 3, wind: {value: 5.4, unit: m/s}, hs: {value: 0.8, unit: m}, tz: {value: 5.5, unit: s}, current: {value: 0.75, unit: m/s}}
    - {number: 4, wind: {value: 7.9, unit: m/s}, hs: {value: 1.3, unit: m}, tz: {value: 6.5, unit: s}, current: {value: 0.75, unit: m/s}}
    - {number: 5, wind: {value: 10.7, unit: m/s}, hs: {value: 2.1, unit: m}, tz: {value: 7.5, unit: s}, current: {value: 0.75, unit: m/s}}
    - {number: 6, wind: {value: 13.8, unit: m/s}, hs: {value: 3.1, unit: m}, tz: {value: 8.5, unit: s}, current: {value: 0.75, unit: m/s}}
    - {number: 7, wind: {value: 17.1, unit: m/s}, hs: {value: 4.2, unit: m}, tz: {value: 9.0, unit: s}, current: {value: 0.75, unit: m/s}}
    - {number: 8, wind: {value: 20.7, unit: m/s}, hs: {value: 5.7, unit: m}, tz: {value: 10.0, unit: s}, current: {value: 0.75, unit: m/s}}
    - {number: 9, wind: {value: 24.4, unit: m/s}, hs: {value: 7.4, unit: m}, tz: {value: 10.5, unit: s}, current: {value: 0.75, unit: m/s}}
    - {number: 10, wind: {value: 28.4, unit: m/s}, hs: {value: 9.5, unit: m}, tz: {value: 11.5, unit: s}, current: {value: 0.75, unit: m/s}}
    - {number: 11, wind: {value: 32.6, unit: m/s}, hs: {value: 12.1, unit: m}, tz: {value: 12.0, unit: s}, current: {value: 0.75, unit: m/s}}
