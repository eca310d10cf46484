# Which pretension and tendon EA keep model 1's tendons taut? A design sweep: 3 pretensions x 3 EA,
# each ballasted to balance (tlpgen/sweeps/design.py), in the paper's load case 2 sea as a JONSWAP
# (Hs 6.6 m, Tp 9.5 s) in layer C with potential flow, 2 seeds, 20 min of statistics:
# 18 runs, well under a minute on 2 cores.
#   tlpgen sweep tlpgen/examples/design_model1.yaml     # -> out/sweeps/design_model1
#   tlpgen design-check out/sweeps/design_model1        # which designs pass, and by how much
name: design_model1
platforms: [model1]
run:
  dt: 0.1
  layer: C
design:
  grid:
    pretension: [3.0e6, 4.5e6, 6.0e6]       # N per tether (model 1's own: 3.92e6)
    tether_ea: [0.75e9, 1.5e9, 3.0e9]        # N (model 1's: 1.5e9, Table 7)
list:
  - {sea: {WaveMod: 2, WaveHs: 6.6, WaveTp: 9.5}, seed: 1, window: 1200}
  - {sea: {WaveMod: 2, WaveHs: 6.6, WaveTp: 9.5}, seed: 2, window: 1200}
criteria:
  tendon_min_tension: {margin: 0.1}         # at least 10 % of the bottom tension at rest left at the slackest
  tendon_strength: false                    # no MBL for model 1's tendons: strength is not assessed here
  snap_load: false
  fatigue: false                            # a design sea state, not DLC 1.2's bins: fatigue is not assessed here
