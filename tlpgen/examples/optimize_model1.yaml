# Model 1 resized to the smallest displacement whose tendons stay taut in the design sea state
# (and, of those, the one with the least tendon steel): the column's diameter and the tendon EA,
# the pretension following from the static balance (the hull's mass stays; the pretension is
# (rho V - M) g / n_t), under constraints at rest that stand in for the sea state's (a pretension
# margin over the wave-induced tension swing, heave and pitch periods below the wave band's), by
# SLSQP with the exact gradients at rest. The draft is not a variable: displacement alone does not
# decide how a volume is split between diameter and draft (every split of the same volume would be
# an optimum). The optimum is then run in that sea in the time domain (optimize_model1_check.yaml,
# potential flow) and judged.
#   tlpgen optimize tlpgen/examples/optimize_model1.yaml                    # -> out/optimize/optimize_model1
#   tlpgen optimize tlpgen/examples/optimize_model1.yaml --check-gradients  # the gradients against differences
name: optimize_model1
platform: model1
hydro: morison                # the optimisation's layer C hydrodynamics (morison or mcf: potential flow's gradient costs BEM solves)
variables:                    # bounds, the fields' units
  diameter: [16.0, 24.0]      # m (model 1's: 18; below about 15.5 m its buoyancy does not carry its weight)
  tether_ea: [0.75e9, 4.0e9]  # N (1.5e9)
objective: {displacement: 1.0, tendon_steel: 1.0}   # m^3 + m^3: the hull's volume, the tendons' steel
constraints:
  tension_min: 7.0e6          # N per tether at rest: 6 MN, which kept model 1 taut in 2 seeds (design_model1),
                              # left one seed of 6 here slack 0.01 % of the time
  heave_period_max: 2.0       # s
  pitch_period_max: 3.9       # s: this JONSWAP (Tp 9.5 s) carries energy down to about 4 s
check: optimize_model1_check.yaml
