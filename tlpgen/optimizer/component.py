"""An OpenMDAO component of layer C at rest for WEIS and other OpenMDAO users (the ``openmdao``
extra): inputs the platform fields along which it differentiates, outputs the still-water
equilibrium, the legs' tensions per tether and the natural periods, with their partials declared
and computed from the exact design gradients (tlpgen.gradients), not by finite differences."""
from __future__ import annotations

import dataclasses

import numpy as np
import openmdao.api as om

from ..errors import InputError
from ..gradients import MORISON_C, at_rest, check_fields

PERIODS = ("surge", "heave", "pitch")
# our units as OpenMDAO's (the fields' schema units; "-" has none)
UNITS = {"m": "m", "kg": "kg", "N": "N", "N/m": "N/m", "kg m^2": "kg*m**2", "rad": "rad", "s": "s", "-": None}


class AtRest(om.ExplicitComponent):
    """Options: platform (a tlpgen Platform), fields (those of tlpgen.gradients.FIELDS to be
    inputs, with their units) and model_options (layer C, Morison by default). Outputs:
    surge, heave (m) and pitch (rad) of the equilibrium, tension (N per tether, per leg) and
    period_<mode> (s). A design no platform can have raises om.AnalysisError (a driver backs off)."""

    def initialize(self):
        self.options.declare("platform")
        self.options.declare("fields", types=(list, tuple, str, np.ndarray))
        self.options.declare("model_options", default=MORISON_C)

    def setup(self):
        from ..sweeps.design import field_meta
        platform = self.options["platform"]
        self._fields = check_fields(platform, self.options["fields"])
        for f in self._fields:
            self.add_input(f, val=float(getattr(platform, f)), units=UNITS.get(field_meta(f)["unit"]))
        rest = at_rest(platform, (), self.options["model_options"])
        for i, (dof, unit) in enumerate(zip(PERIODS, ("m", "m", "rad"))):
            self.add_output(dof, val=rest["equilibrium"][i], units=unit)
        self.add_output("tension", val=rest["tension"], units="N")
        for mode in PERIODS:
            self.add_output(f"period_{mode}", val=rest["periods"][mode], units="s")
        self.declare_partials("*", "*")

    def _at(self, inputs):
        try:
            platform = dataclasses.replace(self.options["platform"],
                                           **{f: float(inputs[f][0]) for f in self._fields})
            return at_rest(platform, self._fields, self.options["model_options"])
        except InputError as exc:
            raise om.AnalysisError(str(exc)) from None

    def compute(self, inputs, outputs):
        rest = self._at(inputs)
        outputs["tension"] = rest["tension"]
        for i, dof in enumerate(PERIODS):
            outputs[dof] = rest["equilibrium"][i]
        for mode in PERIODS:
            outputs[f"period_{mode}"] = rest["periods"][mode]

    def compute_partials(self, inputs, partials):
        rest = self._at(inputs)
        for j, f in enumerate(self._fields):
            for i, dof in enumerate(PERIODS):
                partials[dof, f] = np.atleast_1d(rest["d_equilibrium"][i, j])
            partials["tension", f] = rest["d_tension"][:, j]
            for mode in PERIODS:
                partials[f"period_{mode}", f] = np.atleast_1d(rest["d_periods"][mode][j])
