"""The hull's potential-flow coefficients by Capytaine (the ``bem`` extra), a boundary-element
solver made for this (MODEL.md section 7.2).

The hull is the platform's column, its side wall and its keel disk, meshed axisymmetrically
(Capytaine's RotationSymmetricMesh from the meridian profile, so that the solver uses the
rotation symmetry: a 4608-panel solve of 70 frequencies in about a minute on 2 cores), with a
lid on the waterplane against irregular frequencies (the column's interior sloshing modes, at
2.04 rad/s for an 18 m column, where the surge damping would be 83 % wrong without it). The
vertices sit at the radius at which the polygon has the circle's area, so that the volume and
the waterplane are exact. The spokes are not meshed: slender (k D_s < 0.6 up to 1.7 rad/s) and
deep, they keep their Morison loads. ``method="direct"`` (Capytaine's default indirect method is
2.5-6 % high on the same mesh). The zero-frequency limit comes from the infinite-depth solve
(Capytaine's finite-depth Green function has no kh < 0.1); the infinite-frequency one from the
finite-depth solve.

The solve runs in a child process with one BLAS thread (numpy's and the Green function's
OpenMP threads otherwise compete on a small machine: up to 4.7 times slower), and is checked
for convergence: the mesh is solved again at half the resolution at two frequencies (kR = 0.5
and 2.5) and the change of every coefficient that matters must be within CONVERGENCE_TOL.
"""
from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from ..errors import InputError

# name -> (sectors around the column, panels down the side, panels across the keel's radius)
MESHES = {"coarse": (32, 24, 6), "default": (64, 48, 12), "fine": (128, 96, 24)}
FREQUENCIES = np.round(np.arange(1, 71) * 0.05, 6)     # rad/s: 0.05 to 3.5 (SeaState's WvHiCOff default)
CONVERGENCE_TOL = 0.05     # largest change from half the mesh, of an entry's largest value over frequency
CHECK_KR = (0.5, 2.5)      # kR of the convergence check's frequencies (the wave band, the diffraction regime)
SOLVE_TIMEOUT = 1800.0     # s a solve may take
PANELS_PER_WAVELENGTH = 8  # the mesh resolves waves at least this many panels long


def available() -> bool:
    """Whether Capytaine is installed (the bem extra)."""
    try:
        import capytaine  # noqa: F401
    except Exception:          # not installed, or broken (its own import failing): not available either way
        return False
    return True


def solve(platform, mesh: str = "default", omegas=None, progress: bool = False):
    """The coefficients of the platform's hull (tlpgen.hydro.HydroCoefficients, about the
    still-water origin), with the mesh ``mesh`` (MESHES) at ``omegas`` (rad/s; default
    FREQUENCIES), after the convergence check. Needs Capytaine."""
    if mesh not in MESHES:
        raise InputError(f"mesh = {mesh!r}: must be one of {', '.join(MESHES)}")
    if not available():
        raise InputError(f"potential flow: {platform.name}'s hull has no coefficients, and Capytaine, which would "
                         "solve them, is not installed (or does not import): pip install 'tlpgen[bem]', or give the "
                         "hull's WAMIT files (hydro.wamit in the platform file), or run with --hydro mcf")
    from .coefficients import HydroCoefficients
    s = platform.site
    R = platform.diameter / 2
    top = resolved_frequency(platform, mesh)
    checks = [round(math.sqrt(s.g * kr / R * math.tanh(kr / R * s.water_depth)), 6) for kr in CHECK_KR]
    checks = [w for w in checks if w <= top] or [round(0.8 * top, 6)]
    omegas = FREQUENCIES if omegas is None else np.asarray(omegas, float)
    omegas = np.union1d(omegas[omegas <= top], checks)       # what the mesh resolves, and the checks' frequencies
    job = dict(D=platform.diameter, d=platform.draft, h=s.water_depth, rho=s.rho_water, g=s.g,
               omegas=[float(w) for w in omegas], mesh=list(MESHES[mesh]))
    coarse = list(MESHES["coarse"]) if mesh != "coarse" else [16, 12, 3]
    t0 = time.perf_counter()
    full = _run_child(job, progress, f"BEM solve of {platform.name}'s hull ({mesh} mesh)")
    half = _run_child(dict(job, omegas=checks, mesh=[max(8, m // 2) for m in MESHES[mesh]] if mesh != "coarse"
                           else coarse, limits=False), False, "BEM convergence check")
    change = _convergence(full, half, checks)
    info = dict(solver=f"capytaine {full['version']} (direct method, lid at z = 0)", mesh=mesh, resolved_to=top,
                panels=full["panels"], lid_panels=full["lid_panels"], seconds=round(time.perf_counter() - t0, 1),
                convergence={"omegas": checks, "largest_change": change[0], "entry": change[1],
                             "tolerance": CONVERGENCE_TOL},
                zero_frequency="infinite-depth omega = 0 (Capytaine's finite-depth Green function has no kh < 0.1)")
    if change[0] > CONVERGENCE_TOL:
        raise InputError(f"BEM of {platform.name}'s hull: the {mesh} mesh has not converged: {change[1]} changes by "
                         f"{100 * change[0]:.3g} % from half its resolution (at most {100 * CONVERGENCE_TOL:g} %); "
                         "use a finer mesh (--mesh fine)")
    return HydroCoefficients(**_arrays(full), z_ref=0.0, source=f"Capytaine BEM, {mesh} mesh "
                             f"({full['panels']} + {full['lid_panels']} lid panels)", info=info).resolved()


def resolved_frequency(platform, mesh: str) -> float:
    """The highest frequency (rad/s) the mesh resolves: its largest panel at most an eighth of the
    deep-water wavelength 2 pi g / omega^2 (Capytaine's rule; above it the coefficients, heave's
    damping first, go wrong: negative, on a wide hull). Frequencies above are not solved."""
    n_theta, n_z, n_r = MESHES[mesh]
    R = platform.diameter / 2
    panel = max(2 * math.pi * R / n_theta, platform.draft / n_z, R / n_r)
    return math.sqrt(2 * math.pi * platform.site.g / (PANELS_PER_WAVELENGTH * panel))


def _arrays(res):
    X = np.array(res["X_re"]) + 1j * np.array(res["X_im"])
    return dict(omega=np.array(res["omega"]), A=np.array(res["A"]), B=np.array(res["B"]), X=X,
                A_inf=np.array(res.get("A_inf", np.zeros((3, 3)))), A_0=np.array(res.get("A_0", np.zeros((3, 3)))),
                C=np.array(res["C"]))


def _convergence(full, half, omegas):
    """The largest change (relative to each entry's largest value over frequency) between the
    full mesh at ``omegas`` (among its frequencies) and half its resolution there, over the
    entries that carry the physics (A11, A15, A33, A55, B11, B15, B55, |X1|, |X5|), and which
    entry it is."""
    om = np.array(full["omega"])
    at = [int(np.argmin(np.abs(om - w))) for w in omegas]
    worst = (0.0, "")
    entries = [("A", (0, 0)), ("A", (0, 2)), ("A", (1, 1)), ("A", (2, 2)), ("B", (0, 0)), ("B", (0, 2)),
               ("B", (2, 2)), ("X", 0), ("X", 2)]
    for name, ij in entries:
        if name == "X":
            f = np.abs(np.array(full["X_re"])[:, ij] + 1j * np.array(full["X_im"])[:, ij])
            g = np.abs(np.array(half["X_re"])[:, ij] + 1j * np.array(half["X_im"])[:, ij])
            label = f"|X{ij + 1 if ij < 2 else 5}|"
        else:
            f, g = np.array(full[name])[(slice(None),) + ij], np.array(half[name])[(slice(None),) + ij]
            label = f"{name}{'135'[ij[0]]}{'135'[ij[1]]}"
        scale = float(np.max(np.abs(f))) or 1.0
        change = float(np.max(np.abs(f[at] - g))) / scale
        worst = max(worst, (change, label))
    return worst


def _run_child(job, progress, what):
    """Run the solve in a child process (one BLAS thread), returning its result (a dict)."""
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "job.json"
        path.write_text(json.dumps(job))
        env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": str(min(2, os.cpu_count() or 1))}
        if progress:
            print(f"tlpgen: {what}: {len(job['omegas'])} frequencies (once per hull, then cached)", file=sys.stderr,
                  flush=True)
        try:
            proc = subprocess.run([sys.executable, "-m", "tlpgen.hydro.bem", str(path), str(os.getpid())], env=env,
                                  capture_output=True, text=True, timeout=SOLVE_TIMEOUT)
        except subprocess.TimeoutExpired:
            raise InputError(f"{what}: took more than {SOLVE_TIMEOUT:g} s; use a coarser mesh") from None
        if proc.returncode != 0:
            raise InputError(f"{what} failed: {(proc.stderr.strip().splitlines() or ['no message'])[-1]}")
        return json.loads((Path(tmp) / "result.json").read_text())


def _child(path):
    """The child's solve: a job file's hull and frequencies, its result written beside it."""
    import logging
    logging.disable(logging.WARNING)            # Capytaine's notes (the lid's normals flipped, ...)
    import capytaine as cpt
    job = json.loads(Path(path).read_text())
    D, d, h, rho, g = job["D"], job["d"], job["h"], job["rho"], job["g"]
    n_theta, n_z, n_r = job["mesh"]
    a = 2 * np.pi / n_theta
    R = D / 2 * np.sqrt(a / np.sin(a))            # the polygon of the circle's area
    r = np.linspace(0.0, R, n_r + 1)
    profile = np.array([(ri, 0.0, -d) for ri in r] + [(R, 0.0, zi) for zi in np.linspace(-d, 0.0, n_z + 1)[1:]])
    hull = cpt.RotationSymmetricMesh.from_profile_points(profile, n=n_theta, name="column")
    lid = cpt.mesh_disk(radius=R, center=(0.0, 0.0, 0.0), normal=(0.0, 0.0, 1.0), resolution=(n_r, n_theta),
                        axial_symmetry=True, name="lid")
    origin = np.zeros(3)
    body = cpt.FloatingBody(mesh=hull, lid_mesh=lid, center_of_mass=origin,
                            dofs=cpt.rigid_body_dofs(only=["Surge", "Heave", "Pitch"], rotation_center=origin))
    dofs = list(body.dofs)
    depth = h if np.isfinite(h) else np.inf
    solver = cpt.BEMSolver(method="direct")

    def radiation(omega, water_depth):
        return [cpt.RadiationProblem(body=body, radiating_dof=k, omega=omega, water_depth=water_depth, rho=rho, g=g)
                for k in dofs]
    problems = []
    for w in job["omegas"]:
        problems += radiation(w, depth)
        problems.append(cpt.DiffractionProblem(body=body, omega=w, wave_direction=0.0, water_depth=depth, rho=rho, g=g))
    ds = cpt.assemble_dataset(solver.solve_all(problems, keep_details=False), hydrostatics=False)
    sel = dict(influenced_dof=dofs, radiating_dof=dofs)
    order = ("omega", "influenced_dof", "radiating_dof")
    X = (ds.Froude_Krylov_force + ds.diffraction_force).sel(influenced_dof=dofs).squeeze("wave_direction", drop=True)
    X = X.transpose("omega", "influenced_dof").values
    out = dict(omega=ds.omega.values.tolist(), A=ds.added_mass.sel(**sel).transpose(*order).values.tolist(),
               B=ds.radiation_damping.sel(**sel).transpose(*order).values.tolist(), X_re=X.real.tolist(),
               X_im=X.imag.tolist(), panels=int(hull.nb_faces), lid_panels=int(lid.nb_faces),
               version=cpt.__version__)
    if job.get("limits", True):
        for key, omega, water_depth in (("A_inf", np.inf, depth), ("A_0", 0.0, np.inf)):
            res = [solver.solve(p, keep_details=False) for p in radiation(omega, water_depth)]
            lim = cpt.assemble_dataset(res, hydrostatics=False).added_mass.sel(**sel).squeeze()
            out[key] = lim.transpose("influenced_dof", "radiating_dof").values.tolist()
    C = body.compute_hydrostatic_stiffness(rho=rho, g=g)
    out["C"] = C.sel(influenced_dof=dofs, radiating_dof=dofs).values.tolist()
    (Path(path).parent / "result.json").write_text(json.dumps(out))


if __name__ == "__main__":
    from ..interrupt import end_with_parent      # a SIGKILL of `tlpgen hydro` leaves no orphan solve
    end_with_parent(int(sys.argv[2]) if len(sys.argv) > 2 else os.getppid())
    _child(sys.argv[1])
