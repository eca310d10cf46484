"""An OpenMDAO component of layer C at rest for WEIS and other OpenMDAO users (the ``openmdao``
extra): inputs the platform fields along which it differentiates, outputs the still-water
equilibrium, the legs' tensions per tether and the natural periods, with their partials declared
and computed from the exact design gradients (tlpgen.gradients), not by finite differences."""
from __future__ import annotations

import dataclasses

import numpy as np
import openmdao.api as om

from ..gradients import MORISON_C, at_rest, check_fields

PERIODS = ("surge", "heave", "pitch")


class AtRest(om.ExplicitComponent):
    """Options: platform (a tlpgen Platform), fields (those of tlpgen.gradients.FIELDS to be
    inputs, in the fields' own units) and model_options (layer C, Morison by default). Outputs:
    equilibrium (m, m, rad), tension (N per tether, per leg) and period_<mode> (s)."""

    def initialize(self):
        self.options.declare("platform")
        self.options.declare("fields", types=(list, tuple))
        self.options.declare("model_options", default=MORISON_C)

    def setup(self):
        platform = self.options["platform"]
        self._fields = check_fields(platform, self.options["fields"])
        for f in self._fields:
            self.add_input(f, val=float(getattr(platform, f)))
        rest = at_rest(platform, (), self.options["model_options"])
        self.add_output("equilibrium", val=rest["equilibrium"])
        self.add_output("tension", val=rest["tension"])
        for mode in PERIODS:
            self.add_output(f"period_{mode}", val=rest["periods"][mode])
        self.declare_partials("*", "*")

    def _at(self, inputs):
        platform = dataclasses.replace(self.options["platform"],
                                       **{f: float(inputs[f][0]) for f in self._fields})
        return at_rest(platform, self._fields, self.options["model_options"])

    def compute(self, inputs, outputs):
        rest = self._at(inputs)
        outputs["equilibrium"], outputs["tension"] = rest["equilibrium"], rest["tension"]
        for mode in PERIODS:
            outputs[f"period_{mode}"] = rest["periods"][mode]

    def compute_partials(self, inputs, partials):
        rest = self._at(inputs)
        for j, f in enumerate(self._fields):
            partials["equilibrium", f] = rest["d_equilibrium"][:, j]
            partials["tension", f] = rest["d_tension"][:, j]
            for mode in PERIODS:
                partials[f"period_{mode}", f] = np.atleast_1d(rest["d_periods"][mode][j])
