# Model 1 resized to the smallest displacement whose tendons stay taut in the design sea state
# (and, of those, the one with the least tendon steel): the column's diameter and the tendon EA,
# the pretension following from the static balance (the hull's mass stays; the pretension is
# (rho V - M) g / n_t), by SLSQP with exact gradients. "Taut in the sea" is the linear spectral
# answer in the paper's load case 2 sea (JONSWAP Hs 6.6 m, Tp 9.5 s; MacCamy-Fuchs inertia, the
# drag linearised stochastically): every leg's bottom tension, mean - 3 sigma, at least 1 MN. The
# draft is not a variable: displacement alone does not decide how a volume is split between
# diameter and draft (every split of the same volume would be an optimum). The optimum is then run
# in that sea in the time domain (optimize_model1_check.yaml, potential flow) and judged.
#   tlpgen optimize tlpgen/examples/optimize_model1.yaml                    # -> out/optimize/optimize_model1
#   tlpgen optimize tlpgen/examples/optimize_model1.yaml --check-gradients  # the gradients against differences
name: optimize_model1
platform: model1
hydro: mcf                    # the optimisation's layer C hydrodynamics: MacCamy-Fuchs (model 1's 18 m column is past
                              # Morison's range at its pitch resonance, D / lambda 0.55; potential flow's gradient costs BEM solves)
variables:                    # bounds, the fields' units
  diameter: [16.0, 24.0]      # m (model 1's: 18; below about 15.5 m its buoyancy does not carry its weight)
  tether_ea: [0.75e9, 4.0e9]  # N (1.5e9)
objective: {displacement: 1.0, tendon_steel: 1.0}   # m^3 + m^3: the hull's volume, the tendons' steel
sea: {WaveMod: 2, WaveHs: 6.6, WaveTp: 9.5}         # the design sea state: the paper's load case 2 as a JONSWAP
constraints:
  tension_low_min: 1.0e6      # N per tether, mean - 3 sigma at the anchor: 3 sigma alone (1e5 N) gave an optimum
                              # (D 18.32 m) that the check found slack 0.05 % of the time; 1 MN is about 0.7 sigma
                              # more, i.e. mean - 3.7 sigma >= 0 (the largest of a Gaussian's ~1000 cycles)
check: optimize_model1_check.yaml
