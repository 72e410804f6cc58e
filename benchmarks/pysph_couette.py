"""Start-up Couette flow through warpsph and through PySPH (SISPH and TVF), side by side.

The scene of cases/couette.toml: a channel 0.5 m (periodic in x) by 1 m, walls at y = 0 and 1 m moving at
-1 and +1 m/s, nu = 0.0321 m^2/s, fluid at rest at t = 0, compared at t = 1.14 s with the exact series
(warpsph.analytic): L-inf of |u_x - U| / V over the fluid particles, and the wall time of the time loop
(each code run twice, the second run timed, so that PySPH's Cython compilation and Warp's kernel load are
not counted).

PySPH (pysph 1.0b2 from PyPI) is installed into its own venv, benchmarks/.pysph-venv, the first time
(needs a C compiler; several minutes). Both PySPH schemes use the quintic spline with h = dx, 40 particles
across, 4 layers of wall particles carrying the wall velocity, and PySPH's own boundary treatment.
SISPH: Muta et al. (2020), the incompressible scheme, dt = min(0.25 h / V, 0.125 h^2 / nu).
TVF: Adami et al. (2013), weakly compressible, c0 = 10 V, dt = min(0.25 h / (c0 + V), 0.125 h^2 / nu).

Usage: python benchmarks/pysph_couette.py [--across 40] [--csv out.csv] [--venv DIR]
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
VENV = ROOT / "benchmarks" / ".pysph-venv"
PYSPH = "pysph==1.0b2"

# The PySPH application, run inside the PySPH venv. Written for this comparison.
APP = r'''
import json, sys, time
import numpy as np
from pysph.base.nnps import DomainManager
from pysph.base.utils import get_particle_array
from pysph.solver.application import Application

SCHEME, ACROSS, OUT = sys.argv[1], int(sys.argv[2]), sys.argv[3]
LX, LY, V, NU, RHO0, T_END = 0.5, 1.0, 1.0, 0.0321, 1.0, 1.14
DX = LY / ACROSS
H = DX
LAYERS = 4


class Couette(Application):
    def create_domain(self):
        return DomainManager(xmin=0.0, xmax=LX, periodic_in_x=True)

    def create_particles(self):
        xs = np.arange(DX / 2, LX, DX)
        x, y = np.meshgrid(xs, np.arange(DX / 2, LY, DX))
        fluid = get_particle_array(name="fluid", x=x.ravel(), y=y.ravel(), rho=RHO0)
        yw = np.r_[-DX / 2 - DX * np.arange(LAYERS), LY + DX / 2 + DX * np.arange(LAYERS)]
        x, y = np.meshgrid(xs, yw)
        wall = get_particle_array(name="wall", x=x.ravel(), y=y.ravel(), rho=RHO0)
        self.scheme.setup_properties([fluid, wall])
        for pa in (fluid, wall):
            pa.m[:] = DX * DX * RHO0
            pa.h[:] = H
            if "V" in pa.properties:
                pa.V[:] = 1.0 / (DX * DX)
        wall.u[:] = np.where(wall.y > LY / 2, V, -V)
        return [fluid, wall]

    def create_scheme(self):
        if SCHEME == "sisph":
            from pysph.sph.isph.sisph import SISPHScheme
            s = SISPHScheme(["fluid"], ["wall"], dim=2, nu=NU, rho0=RHO0, c0=10 * V, internal_flow=True)
            dt = min(0.25 * H / V, 0.125 * H * H / NU)
        else:
            from pysph.sph.scheme import TVFScheme
            c0 = 10 * V
            s = TVFScheme(["fluid"], ["wall"], dim=2, rho0=RHO0, c0=c0, nu=NU, p0=c0 * c0 * RHO0, pb=c0 * c0 * RHO0, h0=H)
            dt = min(0.25 * H / (c0 + V), 0.125 * H * H / NU)
        from pysph.base.kernels import QuinticSpline
        s.configure_solver(kernel=QuinticSpline(dim=2), tf=T_END, dt=dt, pfreq=10 ** 9)
        self._dt = dt
        return s


app = Couette(fname=f"couette_{SCHEME}", output_dir=OUT + "_pysph_out")
t0 = time.perf_counter()
app.run(["--disable-output", "-q"])
wall = time.perf_counter() - t0
fluid = [pa for pa in app.particles if pa.name == "fluid"][0]
np.savez(OUT, y=fluid.y, u=fluid.u, t=app.solver.t, steps=app.solver.count, wall=wall, dt=app._dt)
'''


def ensure_venv(venv: Path) -> Path:
    py = venv / "bin" / "python"
    if not py.exists():
        print(f"creating {venv} and installing {PYSPH} (compiles Cython; several minutes)", flush=True)
        subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
        subprocess.run([str(py), "-m", "pip", "install", "-q", PYSPH], check=True)
    return py


def linf(y, u, t):
    import numpy as np

    from warpsph.analytic import couette_antisymmetric

    exact = couette_antisymmetric(np.asarray(y), t, 1.0, 0.0321, 1.0, 0.0)
    return float(np.max(np.abs(np.asarray(u) - exact)))


def run_pysph(py: Path, scheme: str, across: int, tmp: Path) -> dict:
    app = tmp / "couette_app.py"
    app.write_text(APP)
    out = tmp / f"{scheme}.npz"
    env = dict(os.environ, OMP_NUM_THREADS="1")
    for _ in range(2):  # the first run compiles the generated Cython; the second is timed
        r = subprocess.run([str(py), str(app), scheme, str(across), str(out)], cwd=tmp, capture_output=True, text=True, env=env)
        if r.returncode != 0:
            raise RuntimeError(f"PySPH {scheme} failed: {r.stderr.strip().splitlines()[-1] if r.stderr.strip() else r.returncode}")
    import numpy as np

    d = np.load(out)
    return {"code": f"PySPH 1.0b2 {scheme.upper()}", "steps": int(d["steps"]), "t": float(d["t"]), "wall_s": float(d["wall"]),
            "linf_over_V": linf(d["y"], d["u"], float(d["t"]))}


def run_warpsph(across: int) -> dict:
    from warpsph.config import load_case
    from warpsph.simulation import Simulation

    res = None
    for _ in range(2):  # the first run loads Warp's kernels; the second is timed
        sim = Simulation(load_case(ROOT / "cases" / "couette.toml", [f"dx={1.0 / across!r}"]), "cpu")
        t0 = time.perf_counter()
        sim.advance_to(1.14)
        wall = time.perf_counter() - t0
        res = {"code": "warpsph (ISPH, CPU)", "steps": sim.steps, "t": sim.t, "wall_s": wall, "linf_over_V": sim.metrics()["couette_linf"]}
    return res


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--across", type=int, default=40)
    ap.add_argument("--csv", default=None)
    ap.add_argument("--venv", default=str(VENV), help="PySPH's venv (created when missing)")
    args = ap.parse_args()
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    rows = [run_warpsph(args.across)]
    py = ensure_venv(Path(args.venv))
    with tempfile.TemporaryDirectory() as tmp:
        for scheme in ("sisph", "tvf"):
            try:
                rows.append(run_pysph(py, scheme, args.across, Path(tmp)))
            except RuntimeError as e:
                rows.append({"code": f"PySPH 1.0b2 {scheme.upper()}", "error": str(e)})
    print(f"{'code':24s} {'steps':>7s} {'wall [s]':>9s} {'L-inf / V':>10s}   (Couette, {args.across} across, t = 1.14 s)")
    for r in rows:
        if "error" in r:
            print(f"{r['code']:24s} {r['error']}")
        else:
            print(f"{r['code']:24s} {r['steps']:7d} {r['wall_s']:9.2f} {100 * r['linf_over_V']:9.4f} %")
    if args.csv:
        with open(args.csv, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=["code", "steps", "t", "wall_s", "linf_over_V", "error"], restval="")
            w.writeheader()
            w.writerows(rows)
    print(json.dumps(rows))


if __name__ == "__main__":
    main()
