"""How quantities are shown to a person: angular ones in degrees (the printed summary, the .out
files as OpenFAST writes them, the plots), everything else in SI. The Python API, the JSON
summaries and the sweep tables keep radians, with the unit in each key."""
from __future__ import annotations

import numpy as np

ANGULAR = ("angle", "angular_velocity", "angular_acceleration")


def shown(kind: str, unit: str, values):
    """(values, unit) as a person reads them: angular kinds in degrees, the rest as they are."""
    if kind in ANGULAR:
        return np.degrees(values), unit.replace("rad", "deg")
    return values, unit


PLOT_SCALE = {"force": (1e-6, "MN"), "moment": (1e-6, "MN m")}


def plotted(kind: str, unit: str, values):
    """(values, unit) as a plot shows them: :func:`shown`, forces in MN and moments in MN m."""
    if kind in PLOT_SCALE:
        factor, unit = PLOT_SCALE[kind]
        return np.asarray(values) * factor, unit
    return shown(kind, unit, values)


def counted(n: int, noun: str) -> str:
    """n and its noun as a message says them: '1 case', '0 cases', '2 cases'."""
    return f"{n} {noun if n == 1 else noun + 's'}"
