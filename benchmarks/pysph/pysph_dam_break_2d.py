"""The 2D dam break of scenes/dam_break_2d.toml run with PySPH 1.0b2's stock WCSPHScheme.

A code-to-code reference for surf-sim's Martin & Moyce (1952) collapse: the same points as
surf-sim builds at the chosen resolution (src/tools/validation/resolution.rs `at_spacing`),
integrated by PySPH's own WCSPH scheme (pysph.sph.scheme.WCSPHScheme with its default PEC
integrator and WCSPHStep) instead of a hand-written copy of surf-sim's scheme.

Geometry and settings, read from the scene file and scaled to dx = a / N (--per-a N):
  - the column a x 2a (a = 0.1 m) against the left wall, tank 0.6 m long;
  - fluid on the cell-centred lattice min + (k + 1/2) dx of the scene's block, as many points
    as fit (floor(width / dx + 1e-9)); mass rho0 dx^2, density rho0 at rest;
  - walls: the scene's bottom, left and right boxes made ceil(2h / dx) spacings thick outside
    the tank (3 layers at h = 1.3 dx), on the same cell-centred lattice;
  - h = 1.3 dx, dt = 3.5e-5 s * dx / 0.004 m (fixed), end 0.25 s, gravity -9.81 m/s^2;
  - rho0 = 1000, c0 = 30 m/s, gamma = 7, cubic spline kernel (support 2h).
Scheme: WCSPHScheme(alpha (--alpha, default 0), beta = 0, tensile_correction = False,
hg_correction = False, update_h = False, delta_sph = False, summation_density = False), which
means: TaitEOS on fluid and walls; ContinuityEquation (sum_j m_j u_ij . grad W_ij) on the fluid
from fluid + walls and on the walls from the fluid; MomentumEquation (symmetric pressure term,
Monaghan viscosity with alpha, gravity); XSPHCorrection (eps = 0.5, fixed in the scheme);
PECIntegrator with WCSPHStep for fluid and walls (walls have no acceleration and stay put).

The surge front is measured as surf-sim does (src/tools/validation/dam_break.rs): the largest
x of the fluid points within 3 dx of the bed (y < 3 dx), plus dx / 2. It is sampled every
--every seconds of simulated time (to the nearest step) and written to --out as CSV T,Z with
T = t sqrt(2 g / a) and Z = z / a, under a header of '# ' lines saying what produced it.
Prints one JSON line with the run's summary at the end. PySPH's own options pass through
(--openmp with OMP_NUM_THREADS, -d DIR for its log and info files, --disable-output, -q).

Departures from the stock scheme, for diagnosis only (not used for the committed CSVs):
--integrator epec (EPECIntegrator instead of configure_solver's default PECIntegrator) and
--xsph-eps E (the scheme's XSPHCorrection eps, stock 0.5).

    out/pysph-venv/bin/python benchmarks/pysph/pysph_dam_break_2d.py --per-a 25 \
        --out out/front_a25.csv -d out/pysph_dam_break_2d/a25 --disable-output -q
"""

import datetime
import json
import math
import os
import platform
import shlex
import sys
import time
import tomllib

import numpy as np
import pysph
from compyle.config import get_config
from pysph.base.kernels import CubicSpline
from pysph.base.utils import get_particle_array
from pysph.solver.application import Application
from pysph.sph.scheme import WCSPHScheme

HERE = os.path.dirname(os.path.abspath(__file__))
SCENE = os.path.join(HERE, "..", "..", "scenes", "dam_break_2d.toml")
G = 9.81  # the time scale of Table 2 (surf-sim's dam_break::Column uses 9.81 too)


def read_case(path, per_a):
    """The scene at spacing a / per_a, as surf-sim's `at_spacing` makes it."""
    with open(path, "rb") as f:
        scene = tomllib.load(f)
    wanted = {
        "dimension": (scene.get("dimension"), 2),
        "numerics": (scene.get("numerics", {}), {}),
        "fluid.mass": (scene["fluid"].get("mass"), None),
        "time.gravity_ramp": (scene["time"].get("gravity_ramp", 0.0), 0.0),
        "number of fluid blocks": (len(scene.get("fluid_blocks", [])), 1),
        "inflows": (scene.get("inflows", []), []),
        "board": (scene.get("board"), None),
    }
    for key, (got, want) in wanted.items():
        if got != want:
            sys.exit(f"pysph_dam_break_2d.py: {path}: {key} must be {want!r}, got {got!r}")
    if any(b.get("velocity") for b in scene["fluid_blocks"] + scene.get("walls", [])):
        sys.exit(f"pysph_dam_break_2d.py: {path}: box velocities are not reproduced")
    fluid, block = scene["fluid"], scene["fluid_blocks"][0]
    a = block["max"][0] - block["min"][0]
    if block["min"] != [0.0, 0.0]:
        sys.exit(f"pysph_dam_break_2d.py: {path}: the column must stand at the origin")
    # dx = spacing * ratio with ratio = (a / spacing) / per_a: exactly 2 and 0.5 for a/12.5 and
    # a/50, so that dx, h and dt are the values surf-sim's validation computes (base * factor).
    ratio = round(a / fluid["spacing"], 9) / per_a
    dx = fluid["spacing"] * ratio
    h = fluid["h"] * ratio
    thickness = math.ceil(2.0 * h / dx - 1e-9) * dx
    lo, hi = scene["domain"]["min"], scene["domain"]["max"]
    walls = []
    for w in scene["walls"]:
        wmin, wmax = list(w["min"]), list(w["max"])
        for k in range(2):
            if wmin[k] < lo[k]:
                wmin[k] = lo[k] - thickness
            if wmax[k] > hi[k]:
                wmax[k] = hi[k] + thickness
        walls.append((wmin, wmax))
    gravity = scene["time"]["gravity"]
    if gravity[0] != 0.0 or abs(gravity[1] + G) > 1e-12:
        sys.exit(f"pysph_dam_break_2d.py: {path}: gravity must be [0, -{G}], got {gravity}")
    return dict(
        a=a,
        per_a=per_a,
        ratio=ratio,
        dx=dx,
        h=h,
        hdx=h / dx,
        rho0=fluid["rho0"],
        c0=fluid["speed_of_sound"],
        gamma=fluid.get("gamma", 7.0),
        gy=gravity[1],
        dt=scene["time"]["dt"] * ratio,
        end=scene["time"]["end"],
        fluid_box=(block["min"], block["max"]),
        wall_boxes=walls,
        tank_length=hi[0] - lo[0],
        wall_layers=round(thickness / dx),
    )


def lattice(box, dx):
    """Cell-centred points min + (k + 1/2) dx, as many as fit (src/scene/lattice.rs)."""
    lo, hi = np.asarray(box[0], float), np.asarray(box[1], float)
    counts = np.floor((hi - lo) / dx + 1e-9).astype(int)
    axes = [lo[k] + (np.arange(counts[k]) + 0.5) * dx for k in range(2)]
    x, y = np.meshgrid(*axes, indexing="ij")
    return x.ravel(), y.ravel()


class DamBreak2D(Application):
    def initialize(self):
        self.case = None
        self.samples = []  # (t, z)
        self.next_sample = 0  # index k of the next sample time k * every
        self.max_density_error = 0.0  # max |rho / rho0 - 1| of the fluid at the samples
        self.min_wall_gap = math.inf  # least distance of fluid to the first wall layer / dx

    def add_user_options(self, group):
        group.add_argument(
            "--per-a", type=float, dest="per_a", default=25.0, help="resolution a / dx (12.5, 25, 50)"
        )
        group.add_argument("--out", dest="out_csv", default=None, help="CSV of the front (T,Z) to write")
        group.add_argument(
            "--every",
            type=float,
            dest="every",
            default=1e-4,
            help="sample the front every this many seconds of simulated time (to the nearest step)",
        )
        group.add_argument(
            "--integrator",
            choices=["pec", "epec"],
            default="pec",
            help="pec: configure_solver's default PECIntegrator (one evaluation "
            "a step); epec: EPECIntegrator (two)",
        )
        group.add_argument(
            "--xsph-eps",
            type=float,
            dest="xsph_eps",
            default=None,
            help="change the eps of the scheme's XSPHCorrection (stock: 0.5); "
            "a departure from the stock scheme, for diagnosis only",
        )
        group.add_argument("--scene", dest="scene", default=SCENE, help="surf-sim's scene file of the case")

    def consume_user_options(self):
        o = self.options
        if o.per_a <= 0 or o.every <= 0:
            sys.exit("pysph_dam_break_2d.py: --per-a and --every must be > 0")
        self.case = read_case(o.scene, o.per_a)

    def create_scheme(self):
        # The values here are placeholders (h0, c0 ... are set in configure_scheme from the
        # scene); alpha = 0 is the default, overridable by the scheme's own --alpha option.
        return WCSPHScheme(
            ["fluid"],
            ["wall"],
            dim=2,
            rho0=1000.0,
            c0=30.0,
            h0=1.0,
            hdx=1.3,
            gamma=7.0,
            gy=-G,
            alpha=0.0,
            beta=0.0,
            tensile_correction=False,
            hg_correction=False,
            update_h=False,
            delta_sph=False,
            summation_density=False,
        )

    def configure_scheme(self):
        c = self.case
        self.scheme.configure(
            rho0=c["rho0"], c0=c["c0"], h0=c["h"], hdx=c["hdx"], gamma=c["gamma"], gy=c["gy"]
        )
        # The stock integrator (configure_solver's default PECIntegrator, WCSPHStep for every
        # array), fixed dt, no damping, fixed h.
        from pysph.sph.integrator import EPECIntegrator, PECIntegrator

        integrator = EPECIntegrator if self.options.integrator == "epec" else PECIntegrator
        self.scheme.configure_solver(
            kernel=CubicSpline(dim=2),
            integrator_cls=integrator,
            dt=c["dt"],
            tf=c["end"],
            adaptive_timestep=False,
            n_damp=0,
            fixed_h=True,
            pfreq=10**9,
        )

    def create_equations(self):
        equations = self.scheme.get_equations()
        self.xsph_eps = []
        for group in equations:
            for eq in group.equations:
                if type(eq).__name__ == "XSPHCorrection":
                    if self.options.xsph_eps is not None:
                        eq.eps = self.options.xsph_eps
                    self.xsph_eps.append(eq.eps)
        return equations

    def create_particles(self):
        c = self.case
        dx, rho0, h = c["dx"], c["rho0"], c["h"]
        xf, yf = lattice(c["fluid_box"], dx)
        walls = [lattice(b, dx) for b in c["wall_boxes"]]
        xw = np.concatenate([w[0] for w in walls])
        yw = np.concatenate([w[1] for w in walls])
        fluid = get_particle_array(name="fluid", x=xf, y=yf, m=rho0 * dx * dx, h=h, rho=rho0)
        wall = get_particle_array(name="wall", x=xw, y=yw, m=rho0 * dx * dx, h=h, rho=rho0)
        self.scheme.setup_properties([fluid, wall])
        self.samples = [(0.0, self.front(fluid))]
        self.next_sample = 1
        return [fluid, wall]

    def front(self, fluid):
        """Largest x of the fluid points within 3 dx of the bed, plus dx / 2 (m)."""
        dx = self.case["dx"]
        x, y = fluid.get("x", only_real_particles=True), fluid.get("y", only_real_particles=True)
        on_bed = y < 3.0 * dx
        return float(np.max(x[on_bed])) + 0.5 * dx if on_bed.any() else float("nan")

    def check(self, fluid):
        """Track the density error and how close the fluid comes to the first wall layer (its
        points at dx/2 outside the tank): a gap <= 0 means fluid went through the walls."""
        dx = self.case["dx"]
        rho = fluid.get("rho", only_real_particles=True)
        x, y = fluid.get("x", only_real_particles=True), fluid.get("y", only_real_particles=True)
        err = float(np.max(np.abs(rho / self.case["rho0"] - 1.0)))
        self.max_density_error = max(self.max_density_error, err)
        gap = min(x.min() + 0.5 * dx, y.min() + 0.5 * dx, self.case["tank_length"] + 0.5 * dx - x.max()) / dx
        self.min_wall_gap = min(self.min_wall_gap, gap)

    def post_step(self, solver):
        # Called after the step, before solver.t is advanced: the state is at t + dt.
        t = solver.t + solver.dt
        every = self.options.every
        if t >= self.next_sample * every - 0.5 * solver.dt:
            fluid = self.particles[0]
            self.samples.append((t, self.front(fluid)))
            self.check(fluid)
            while self.next_sample * every - 0.5 * solver.dt <= t:
                self.next_sample += 1


def main():
    started = time.perf_counter()
    app = DamBreak2D(fname="dam_break_2d")
    app.setup()
    compiled = time.perf_counter()
    app.solve()
    finished = time.perf_counter()
    c, s, o = app.case, app.scheme, app.options
    fluid = app.particles[0]
    t_end = app.solver.t
    finite = bool(np.isfinite(fluid.get("rho")).all() and np.isfinite(fluid.get("u")).all())
    scale = math.sqrt(2.0 * G / c["a"])
    rows = [(t * scale, z / c["a"]) for t, z in app.samples]
    settings = (
        f"WCSPHScheme(alpha={s.alpha}, beta={s.beta}, tensile_correction={s.tensile_correction}, "
        f"hg_correction={s.hg_correction}, update_h={s.update_h}, delta_sph={s.delta_sph}, "
        f"summation_density={s.summation_density}, gamma={s.gamma}, rho0={s.rho0}, c0={s.c0}, "
        f"h0={c['h']:.6g}, hdx={c['hdx']:.6g}, gy={s.gy})"
    )
    integrator = type(app.solver.integrator).__name__
    steppers = sorted({type(v).__name__ for v in app.solver.integrator.steppers.values()})
    summary = {
        "code": "pysph",
        "version": pysph.__version__,
        "per_a": c["per_a"],
        "dx": c["dx"],
        "h": c["h"],
        "dt": c["dt"],
        "end": t_end,
        "steps": app.solver.count,
        "fluid": int(fluid.get_number_of_particles()),
        "wall": int(app.particles[1].get_number_of_particles()),
        "wall_layers": c["wall_layers"],
        "alpha": s.alpha,
        "integrator": integrator,
        "xsph_eps": app.xsph_eps,
        "finite": finite,
        "setup_s": compiled - started,
        "solve_s": finished - compiled,
        "front_end_Z": rows[-1][1],
        "max_density_error": app.max_density_error,
        "min_wall_gap_dx": app.min_wall_gap,
        "openmp": bool(get_config().use_openmp),
    }
    if o.out_csv:
        from importlib.metadata import PackageNotFoundError, version

        versions = {}
        for name in ("compyle", "Cython"):
            try:
                versions[name] = version(name)
            except PackageNotFoundError:
                pass
        threads = (
            "OpenMP, OMP_NUM_THREADS=" + os.environ.get("OMP_NUM_THREADS", "?")
            if summary["openmp"]
            else "serial"
        )
        nx, ny = (int(np.floor((hi - lo) / c["dx"] + 1e-9)) for lo, hi in zip(*c["fluid_box"], strict=True))
        header = [
            f"PySPH {pysph.__version__} (stock scheme) on surf-sim's 2D Martin & Moyce dam break "
            f"(scenes/dam_break_2d.toml) at dx = a/{c['per_a']:g} = {c['dx']:.6g} m",
            f"made by benchmarks/pysph/pysph_dam_break_2d.py on "
            f"{datetime.datetime.now().astimezone().isoformat(timespec='seconds')}, "
            f"Python {platform.python_version()}, numpy {np.__version__}, "
            f"compyle {versions.get('compyle', '?')}, Cython {versions.get('Cython', '?')}",
            "command: "
            + shlex.join(["python", "benchmarks/pysph/pysph_dam_break_2d.py"] + sys.argv[1:])
            + (f" (run by {os.environ['MADE_BY']})" if os.environ.get("MADE_BY") else ""),
            "scheme: " + settings,
            f"integrator: {integrator} with {', '.join(steppers)} (fluid and walls); "
            f"XSPHCorrection eps = {', '.join(f'{e:g}' for e in app.xsph_eps)} "
            f"({'stock' if o.xsph_eps is None else 'NOT the stock 0.5'}); walls: dynamic "
            f"(TaitEOS + ContinuityEquation from the fluid, no floor)",
            f"kernel: CubicSpline(dim=2), h = {c['hdx']:.6g} dx; fixed dt = {c['dt']:.6g} s, "
            f"end t = {t_end:.6g} s ({app.solver.count} steps); gravity {c['gy']} m/s^2",
            f"points: {summary['fluid']} fluid ({nx} x {ny}, the cell-centred lattice that fits "
            f"in the column {c['fluid_box'][1][0]:g} x {c['fluid_box'][1][1]:g} m), "
            f"{summary['wall']} wall "
            f"({c['wall_layers']} layers: bottom, left, right); m = rho0 dx^2",
            f"front z = max x of fluid points with y < 3 dx, + dx/2; sampled every "
            f"{o.every:g} s; T = t sqrt(2 g / a), Z = z / a, a = {c['a']:g} m, g = {G}",
            f"run: finite = {finite}; at the samples max |rho/rho0 - 1| "
            f"{app.max_density_error:.3g}, least fluid-to-wall-layer gap "
            f"{app.min_wall_gap:.2f} dx (1 at rest); wall time {finished - started:.1f} s "
            f"(setup and compilation {compiled - started:.1f} s), " + threads,
        ]
        os.makedirs(os.path.dirname(os.path.abspath(o.out_csv)), exist_ok=True)
        with open(o.out_csv, "w") as f:
            for line in header:
                f.write("# " + line + "\n")
            f.write("T,Z\n")
            for T, Z in rows:
                f.write(f"{T:.5f},{Z:.5f}\n")
        summary["out"] = o.out_csv
        summary["rows"] = len(rows)
    print(json.dumps(summary))
    if not finite:
        sys.exit("pysph_dam_break_2d.py: the run went non-finite")


if __name__ == "__main__":
    main()
