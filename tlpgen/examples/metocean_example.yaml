# A metocean table for tlpgen's DLCs (tlpgen/sweeps/dlc.py): hub-height wind speed bins with their
# conditional sea states and probabilities, and the 50-year conditions. AN EXAMPLE, not a site:
# bring your site's table for a real design.
source: >-
  Hs and Tp of the normal (NSS) and severe (SSS) sea states and the 50-year sea state: the example
  metocean table of WEIS's DLC documentation (WISDEM/WEIS docs/dlc_generator.rst, metocean_conditions,
  the bins at 5 to 25 m/s). Probabilities: a Rayleigh distribution of the hub wind speed with mean
  10 m/s (IEC 61400-1 class I, V_ave = 0.2 V_ref), over bins 2 m/s wide centred on each speed,
  normalised to the operating range 4 to 26 m/s. 50-year wind: V_ref = 50 m/s (IEC 61400-1 class I,
  the NREL 5-MW's class IB).
I_ref: 0.14             # IEC 61400-1 turbulence category B (the NREL 5-MW's class IB)
bins:                   # wind_speed m/s at the hub; Hs m, Tp s; probability: share of the operating time
  - {wind_speed: 5.0,  Hs: 0.87, Tp: 8.3, Hs_severe: 9.7, Tp_severe: 13.6, probability: 0.1462}
  - {wind_speed: 7.0,  Hs: 0.99, Tp: 7.7, Hs_severe: 9.7, Tp_severe: 13.6, probability: 0.1697}
  - {wind_speed: 9.0,  Hs: 1.15, Tp: 7.1, Hs_severe: 9.7, Tp_severe: 13.6, probability: 0.1699}
  - {wind_speed: 11.0, Hs: 1.34, Tp: 6.3, Hs_severe: 9.7, Tp_severe: 13.6, probability: 0.1519}
  - {wind_speed: 13.0, Hs: 1.58, Tp: 6.1, Hs_severe: 9.7, Tp_severe: 13.6, probability: 0.1234}
  - {wind_speed: 15.0, Hs: 1.82, Tp: 6.2, Hs_severe: 9.7, Tp_severe: 13.6, probability: 0.0919}
  - {wind_speed: 17.0, Hs: 2.08, Tp: 6.2, Hs_severe: 9.7, Tp_severe: 13.6, probability: 0.0632}
  - {wind_speed: 19.0, Hs: 2.34, Tp: 6.7, Hs_severe: 9.7, Tp_severe: 13.6, probability: 0.0402}
  - {wind_speed: 21.0, Hs: 2.66, Tp: 7.1, Hs_severe: 9.7, Tp_severe: 13.6, probability: 0.0238}
  - {wind_speed: 23.0, Hs: 2.98, Tp: 7.1, Hs_severe: 9.7, Tp_severe: 13.6, probability: 0.0131}
  - {wind_speed: 25.0, Hs: 3.28, Tp: 7.7, Hs_severe: 9.7, Tp_severe: 13.6, probability: 0.0067}
extreme: {wind_speed: 50.0, Hs: 9.7, Tp: 13.6}   # 50-year: V_ref (IEC class I); WEIS's wave_height50, wave_period50
