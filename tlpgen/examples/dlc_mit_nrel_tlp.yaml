# A small DLC set for the MIT/NREL TLP (layer C, potential flow: the engineering model) from the
# example metocean table: DLC 1.2 at every bin (fatigue), 1.6 at three bins and 6.1 (ultimate),
# 2 seeds each, 1 h of statistics after the ramp: 30 runs, well under a minute on 2 cores.
#   tlpgen sweep tlpgen/examples/dlc_mit_nrel_tlp.yaml       # -> out/sweeps/dlc_mit_nrel_tlp
#   tlpgen design-check out/sweeps/dlc_mit_nrel_tlp          # DESIGN_CHECK.md; exit 0 pass, 4 fail or incomplete
name: dlc_mit_nrel_tlp
platforms: [mit_nrel_tlp]
run:
  dt: 0.1                # s, output step
  layer: C               # potential flow (layer C's default hydrodynamics), tethers that go slack
dlc:
  metocean: metocean_example.yaml
  window: 3600           # s of statistics per case, the ramp excluded (IEC 61400-3-1: 1 h)
  cases:
    - {dlc: "1.2", seeds: 2}
    - {dlc: "1.6", seeds: 2, wind_speeds: [11.0, 17.0, 25.0]}
    - {dlc: "6.1", seeds: 2}
criteria:
  tendon_min_tension: {margin: 0.0}      # tendons stay taut
  tendon_strength:
    mbl: 1.5e7           # N: assumption, a 0.127 m steel tendon (r-test's MAP Diam) of about 15 MN breaking load; give yours
  fatigue:
    # The tendon's steel area: r-test's 116.027 kg/m in air / 7850 kg/m^3 (NRELOffshrBsline5MW_MIT_NREL_TLP_MAP.dat,
    # line 4). The D curve in seawater with cathodic protection stands in for the tendon's own (a wire
    # rope's T-N curve, DNV-OS-E301, where the tendon is a rope): an illustration, not a certified curve.
    sn_curve: {curve: D-seawater-cp, area: 0.01478}
    design_life_years: 25
    dff: 10
