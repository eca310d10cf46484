# The time-domain check of tlpgen/examples/optimize_model1.yaml's optimum (its platform and design
# are the optimisation's): the paper's load case 2 sea as a JONSWAP (Hs 6.6 m, Tp 9.5 s), layer C
# with potential flow (the engineering model, not the optimisation's linear MacCamy-Fuchs answer:
# the hull's coefficients are solved once for the new diameter, about a minute), 6 seeds, 20 min of
# statistics each.
name: optimize_model1_check
platforms: [model1]
run:
  dt: 0.1
  layer: C
  hydro: potential
grid:                   # 6 seeds: the mean of their maxima (IEC 61400-1), its interval narrower than 2 seeds give
  sea: [{WaveMod: 2, WaveHs: 6.6, WaveTp: 9.5}]
  seed: [1, 2, 3, 4, 5, 6]
  window: [1200]
criteria:
  tendon_min_tension: {margin: 0.0}         # the tendons stay taut: the seeds' mean bottom-tension minimum above 0,
                                            # and no seed slack
  tendon_strength: false                    # no MBL for model 1's tendons: strength is not assessed here
  snap_load: false                          # taut tendons have no snaps; slack is judged by its own criterion
  fatigue: false                            # one design sea state, not DLC 1.2's bins
