"""The optimisation's report in its folder: OPTIMIZE.md (the design before and after, the
objective, each constraint's margin, the natural periods and tensions at rest, the time-domain
check's verdict), optimize.json and convergence.png."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..files import atomic_write, figure, fit_text, save_figure
from ..sweeps.design import axis_label
from .solve import HEAVE_SHARE
from .spec import CONSTRAINTS, OBJECTIVES, describe


def summary(spec: dict, result: dict, verdict: dict | None, skipped: str = "") -> dict:
    """What the report says, as data (optimize.json)."""
    def state(e):
        rest = e["rest"]
        return dict(values=dict(zip(spec["fields"], map(float, e["x"]))), objective=float(e["objective"]),
                    quantities=e["quantities"],
                    margins=dict(zip(e["names"], map(float, e["margins"]))),
                    periods_s={k: float(v) for k, v in rest["periods"].items()},
                    tension_N=[float(v) for v in rest["tension"]],
                    equilibrium=[float(v) for v in rest["equilibrium"]])
    return dict(name=spec["name"], source=spec["source"], platform=spec["platform"].name,
                hydro=spec["options"].hydro_model, objective=spec["objective"], constraints=spec["constraints"],
                sea=spec["sea"].describe() if spec.get("sea") is not None else None,
                bounds=dict(zip(spec["fields"], spec["bounds"])), converged=result["converged"],
                message=result["message"], iterations=result["iterations"], evaluations=result["evaluations"],
                resumed_at=result.get("resumed_at"),
                start=state(result["at_start"]), optimum=state(result["at_optimum"]), history=result["history"],
                check_skipped=skipped,
                check=None if verdict is None else dict(folder=verdict["folder"], passed=verdict["passed"],
                                                         lines=_verdict_lines(verdict)))


def _verdict_lines(verdict) -> list:
    """design-check's own summary of the check sweep (tlpgen.tables.design_check)."""
    from ..tables import design_check
    return design_check(verdict)


def markdown(s: dict) -> str:
    text, unit = describe(s["objective"])
    a, b = s["start"], s["optimum"]
    lines = [f"# Optimisation: {s['name']}", "",
             f"{s['platform']}, layer C with {s['hydro']} hydrodynamics, at rest"
             f"{'' if s.get('sea') is None else ' and in ' + s['sea'] + ' (the linear spectral answer)'}: minimise {text}"
             f"{'' if unit == 'weighted' else f' ({unit})'}; "
             f"SLSQP with exact gradients (tlpgen.gradients{'' if s.get('sea') is None else ', tlpgen.spectral_gradients'}), "
             f"{s['iterations']} iterations, "
             + ("" if s.get("resumed_at") is None else f"resumed from iteration {s['resumed_at']} of its log, ")
             + f"{s['evaluations']} evaluations{'' if s.get('resumed_at') is None else ' in the resumed run'}: "
             f"{'converged' if s['converged'] else 'NOT converged'} "
             f"({s['message']}).", "", "| | start | optimum | bounds |", "|---|---|---|---|"]
    for f, (lo, hi) in s["bounds"].items():
        lines.append(f"| {axis_label(f)} | {a['values'][f]:.6g} | {b['values'][f]:.6g} | {lo:g} - {hi:g} |")
    for k, u in OBJECTIVES.items():
        if k in b["quantities"]:            # the sea's only with a sea
            lines.append(f"| {k} ({u}) | {a['quantities'][k]:.6g} | {b['quantities'][k]:.6g} | |")
    lines.append(f"| **objective** ({unit}) | {a['objective']:.6g} | **{b['objective']:.6g}** | |")
    for k in b["periods_s"]:
        lines.append(f"| {k} period (s) | {a['periods_s'][k]:.4f} | {b['periods_s'][k]:.4f} | |")
    lines.append(f"| tension per tether at rest, least leg (N) | {min(a['tension_N']):.4g} | {min(b['tension_N']):.4g} | |")
    lines += ["", "| constraint | limit | margin at the optimum |", "|---|---|---|"]
    for name, margin in b["margins"].items():
        key = name.split(" (")[0]
        if key in s["constraints"]:
            limit, unit = f"{s['constraints'][key]:g} {CONSTRAINTS[key][0]}", CONSTRAINTS[key][0]
        else:                                # the optimiser's own (tlpgen.optimizer.solve.HEAVE_SHARE)
            limit, unit = f"{'-' if key.endswith('min') else '+'}{100 * HEAVE_SHARE:g} % of the draft", "m"
        lines.append(f"| {name} | {limit} | {margin:.4g} {unit} |")
    c = s["check"]
    lines += ["", ("The constraints are at rest (the still-water equilibrium and its natural periods)" +
                   ("" if s.get("sea") is None else " and in the sea by the linear spectral answer (Morison or "
                    "MacCamy-Fuchs, the drag linearised stochastically, on the start's frequency grid)") +
                   ": the optimum's behaviour in a sea, nonlinear, is the time-domain check's.")]
    if c is None:
        lines.append(f"The optimum is not judged in the time domain: {s['check_skipped'] or 'no check sweep was given'}.")
    else:
        lines.append(f"Time-domain check ({c['folder']}/DESIGN_CHECK.md): **{'PASS' if c['passed'] else 'not a pass'}**:")
        lines += ["", "```text", *c["lines"], "```"]
    return "\n".join(lines) + "\n"


def write(s: dict, out: Path) -> list:
    """OPTIMIZE.md, optimize.json and convergence.png in ``out``."""
    out = Path(out)
    files = [atomic_write(out / "OPTIMIZE.md", markdown(s).encode()),
             atomic_write(out / "optimize.json", (json.dumps(s, indent=1, default=float) + "\n").encode())]
    if s["history"]:
        from matplotlib.ticker import MaxNLocator
        fig, (a1, a2) = figure(2, 1, figsize=(6.0, 5.0), sharex=True, margins=(0.9, 0.5, 0.15, 0.5, 0.25))
        it = [h["iteration"] for h in s["history"]]
        a1.plot(it, [h["objective"] for h in s["history"]], "o-", ms=3)
        a1.set_ylabel(fit_text(f"objective ({describe(s['objective'])[1]})", 1.5, 8), fontsize=8)
        a2.plot(it, [100 * h["worst_margin"] for h in s["history"]], "o-", ms=3, color="C1")
        a2.axhline(0.0, color="k", lw=0.8, ls="--")
        a2.set_ylabel("worst constraint margin\n(% of its limit; >= 0 holds)", fontsize=8)
        a2.set_xlabel("SLSQP iteration (0: the start)", fontsize=8)
        a2.xaxis.set_major_locator(MaxNLocator(integer=True))
        a1.set_title(fit_text(f"{s['name']}: {describe(s['objective'])[0]}, and the worst margin per iteration", 5.0, 8),
                     fontsize=8)
        for a in (a1, a2):
            a.grid(alpha=0.3)
        files.append(save_figure(fig, out / "convergence.png", dpi=100))
    return files
