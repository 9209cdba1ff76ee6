"""The 3D dam break of benchmarks/pysph/dam_break_3d.toml, built by hand in PySPH 1.0b2.

The case is read from that scene file (the one surf-sim runs): the same points (cell-centred
lattice in the same boxes), mass rho0 dx^3, h, cubic spline (support 2h), Tait (rho0, c0,
gamma), gravity, fixed dt, dynamic walls, periodic in z, and the same one-evaluation leapfrog
as surf-sim (src/leapfrog.rs, src/sim.rs):

    a(t)      = g - sum_j m_j (p_i / rho_i^2 + p_j / rho_j^2) grad W_ij     (fluid)
    u_half   += a(t) dt                                                   (kick)
    drho/dt   = rho_i sum_j (m_j / rho_j) (u_half_i - u_half_j) . grad W_ij (fluid; walls: fluid only)
    x        += u_half dt;  rho += drho/dt dt;  u = u_half + a dt / 2     (fluid)
    rho_wall  = max(rho_wall + drho/dt dt, rho0)                          (dynamic walls)

Prints one JSON line: seconds per step over --steps steps after --warmup steps (compilation,
particle creation and the warm-up are not timed). OpenMP with --openmp; its thread count comes
from OMP_NUM_THREADS.
"""

import argparse
import json
import os
import sys
import time
import tomllib

import numpy as np
from pysph.base.kernels import CubicSpline
from pysph.base.nnps import DomainManager, LinkedListNNPS
from pysph.base.utils import get_particle_array
from pysph.sph.acceleration_eval import AccelerationEval
from pysph.sph.equation import Equation, Group
from pysph.sph.integrator import Integrator
from pysph.sph.integrator_step import IntegratorStep
from pysph.sph.sph_compiler import SPHCompiler

SCENE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "dam_break_3d.toml")


def read_case(path):
    """The case from surf-sim's scene file, refusing what this script does not reproduce."""
    with open(path, "rb") as f:
        scene = tomllib.load(f)
    numerics = scene.get("numerics", {})
    wanted = {
        "dimension": (scene.get("dimension"), 3),
        "domain.periodic": (scene["domain"].get("periodic"), [False, False, True]),
        "numerics.boundary_density": (numerics.get("boundary_density", "reference"), "dynamic"),
        "numerics.artificial_viscosity": (numerics.get("artificial_viscosity", 0.0), 0.0),
        "numerics.density_update": (numerics.get("density_update", "staggered"), "staggered"),
        "fluid.mass": (scene["fluid"].get("mass"), None),
        "time.gravity_ramp": (scene["time"].get("gravity_ramp", 0.0), 0.0),
        "inflows": (scene.get("inflows", []), []),
        "board": (scene.get("board"), None),
    }
    for key, (got, want) in wanted.items():
        if got != want:
            sys.exit(f"pysph_dam_break_3d.py: {path}: {key} must be {want!r}, got {got!r}")
    if any(b.get("velocity") for b in scene.get("fluid_blocks", []) + scene.get("walls", [])):
        sys.exit(f"pysph_dam_break_3d.py: {path}: box velocities are not reproduced")
    fluid = scene["fluid"]
    return dict(
        dx=fluid["spacing"],
        h=fluid["h"],
        rho0=fluid["rho0"],
        c0=fluid["speed_of_sound"],
        gamma=fluid.get("gamma", 7.0),
        gravity=scene["time"]["gravity"],
        dt=scene["time"]["dt"],
        fluid_boxes=[(b["min"], b["max"]) for b in scene["fluid_blocks"]],
        wall_boxes=[(b["min"], b["max"]) for b in scene["walls"]],
        z_period=(scene["domain"]["min"][2], scene["domain"]["max"][2]),
    )


def lattice(box, dx):
    """Cell-centred points min + (k + 1/2) dx, as src/scene/lattice.rs (last axis fastest)."""
    lo, hi = np.asarray(box[0]), np.asarray(box[1])
    counts = np.floor((hi - lo) / dx + 1e-9).astype(int)
    axes = [lo[a] + (np.arange(counts[a]) + 0.5) * dx for a in range(3)]
    x, y, z = np.meshgrid(*axes, indexing="ij")
    return x.ravel(), y.ravel(), z.ravel()


def particle_array(name, boxes, case):
    dx, rho0 = case["dx"], case["rho0"]
    pts = [lattice(b, dx) for b in boxes]
    x, y, z = (np.concatenate([p[a] for p in pts]) for a in range(3))
    n = x.size
    props = ["uhalf", "vhalf", "whalf", "au", "av", "aw", "arho", "prho2"]
    pa = get_particle_array(
        name=name,
        x=x,
        y=y,
        z=z,
        m=np.full(n, rho0 * dx**3),
        h=np.full(n, case["h"]),
        rho=np.full(n, rho0),
        additional_props=props,
    )
    return pa


class TaitPressure(Equation):
    """p / rho^2 from Tait's equation p = c0^2 rho0 / gamma ((rho / rho0)^gamma - 1)."""

    def __init__(self, dest, sources, rho0, c0, gamma):
        self.rho0 = rho0
        self.gamma = gamma
        self.stiffness = c0 * c0 * rho0 / gamma
        super().__init__(dest, sources)

    def initialize(self, d_idx, d_rho, d_p, d_prho2):
        p = self.stiffness * (pow(d_rho[d_idx] / self.rho0, self.gamma) - 1.0)
        d_p[d_idx] = p
        d_prho2[d_idx] = p / (d_rho[d_idx] * d_rho[d_idx])


class MomentumAndKick(Equation):
    """The pressure acceleration plus gravity, then the kick u_half += a dt."""

    def __init__(self, dest, sources, gravity):
        self.gx, self.gy, self.gz = gravity
        super().__init__(dest, sources)

    def initialize(self, d_idx, d_au, d_av, d_aw):
        d_au[d_idx] = 0.0
        d_av[d_idx] = 0.0
        d_aw[d_idx] = 0.0

    def loop(self, d_idx, s_idx, d_prho2, s_prho2, s_m, d_au, d_av, d_aw, DWIJ):
        f = s_m[s_idx] * (d_prho2[d_idx] + s_prho2[s_idx])
        d_au[d_idx] -= f * DWIJ[0]
        d_av[d_idx] -= f * DWIJ[1]
        d_aw[d_idx] -= f * DWIJ[2]

    def post_loop(self, d_idx, d_au, d_av, d_aw, d_uhalf, d_vhalf, d_whalf, dt):
        d_au[d_idx] += self.gx
        d_av[d_idx] += self.gy
        d_aw[d_idx] += self.gz
        d_uhalf[d_idx] += d_au[d_idx] * dt
        d_vhalf[d_idx] += d_av[d_idx] * dt
        d_whalf[d_idx] += d_aw[d_idx] * dt


class Continuity(Equation):
    """drho_i/dt = rho_i sum_j (m_j / rho_j) (u_half_i - u_half_j) . grad W_ij."""

    def initialize(self, d_idx, d_arho):
        d_arho[d_idx] = 0.0

    def loop(
        self,
        d_idx,
        s_idx,
        d_rho,
        d_arho,
        s_m,
        s_rho,
        d_uhalf,
        d_vhalf,
        d_whalf,
        s_uhalf,
        s_vhalf,
        s_whalf,
        DWIJ,
    ):
        vdotdw = (
            (d_uhalf[d_idx] - s_uhalf[s_idx]) * DWIJ[0]
            + (d_vhalf[d_idx] - s_vhalf[s_idx]) * DWIJ[1]
            + (d_whalf[d_idx] - s_whalf[s_idx]) * DWIJ[2]
        )
        d_arho[d_idx] += d_rho[d_idx] * s_m[s_idx] / s_rho[s_idx] * vdotdw


class FluidDrift(IntegratorStep):
    def stage1(
        self,
        d_idx,
        d_x,
        d_y,
        d_z,
        d_u,
        d_v,
        d_w,
        d_uhalf,
        d_vhalf,
        d_whalf,
        d_au,
        d_av,
        d_aw,
        d_rho,
        d_arho,
        dt,
    ):
        d_x[d_idx] += d_uhalf[d_idx] * dt
        d_y[d_idx] += d_vhalf[d_idx] * dt
        d_z[d_idx] += d_whalf[d_idx] * dt
        d_u[d_idx] = d_uhalf[d_idx] + d_au[d_idx] * 0.5 * dt
        d_v[d_idx] = d_vhalf[d_idx] + d_av[d_idx] * 0.5 * dt
        d_w[d_idx] = d_whalf[d_idx] + d_aw[d_idx] * 0.5 * dt
        d_rho[d_idx] += d_arho[d_idx] * dt


class DynamicWall(IntegratorStep):
    def __init__(self, rho0):
        self.rho0 = rho0
        super().__init__()

    def stage1(self, d_idx, d_rho, d_arho, dt):
        rho = d_rho[d_idx] + d_arho[d_idx] * dt
        if rho < self.rho0:
            rho = self.rho0
        d_rho[d_idx] = rho


class OneEvaluationLeapfrog(Integrator):
    """One neighbour update and one evaluation per step, as surf-sim's step."""

    def one_timestep(self, t, dt):
        self.compute_accelerations()
        self.stage1()
        self.update_domain()
        self.do_post_stage(dt, 1)


def equations(case):
    eos = dict(rho0=case["rho0"], c0=case["c0"], gamma=case["gamma"])
    return [
        Group(
            equations=[
                TaitPressure(dest="fluid", sources=None, **eos),
                TaitPressure(dest="wall", sources=None, **eos),
            ]
        ),
        Group(
            equations=[
                MomentumAndKick(dest="fluid", sources=["fluid", "wall"], gravity=case["gravity"]),
            ]
        ),
        Group(
            equations=[
                Continuity(dest="fluid", sources=["fluid", "wall"]),
                Continuity(dest="wall", sources=["fluid"]),
            ]
        ),
    ]


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--scene", default=SCENE, help="surf-sim's scene file of the case")
    parser.add_argument("--steps", type=int, default=30, help="timed steps (>= 1)")
    parser.add_argument("--warmup", type=int, default=10, help="untimed steps first (>= 0)")
    parser.add_argument("--openmp", action="store_true", help="OpenMP (threads: OMP_NUM_THREADS)")
    parser.add_argument(
        "--cache-nnps", action="store_true", help="cache the neighbour lists (PySPH's --cache-nnps)"
    )
    args = parser.parse_args()
    if args.steps < 1 or args.warmup < 0:
        sys.exit("pysph_dam_break_3d.py: --steps must be >= 1 and --warmup >= 0")

    from compyle.config import get_config

    get_config().use_openmp = args.openmp

    case = read_case(args.scene)
    dt, rho0 = case["dt"], case["rho0"]
    fluid = particle_array("fluid", case["fluid_boxes"], case)
    wall = particle_array("wall", case["wall_boxes"], case)
    # The kick of the first step starts from u_half(-dt/2) = u(0) - a(0) dt/2 (3.16); at t = 0
    # every pressure is zero, so a(0) = g.
    for name, g in zip(("uhalf", "vhalf", "whalf"), case["gravity"], strict=True):
        getattr(fluid, name)[:] = -g * 0.5 * dt
    arrays = [fluid, wall]

    kernel = CubicSpline(dim=3)
    a_eval = AccelerationEval(arrays, equations(case), kernel, backend="cython")
    integrator = OneEvaluationLeapfrog(fluid=FluidDrift(), wall=DynamicWall(rho0=rho0))
    SPHCompiler(a_eval, integrator).compile()
    zmin, zmax = case["z_period"]
    domain = DomainManager(zmin=zmin, zmax=zmax, periodic_in_z=True)
    # PySPH's default NNPS (Application: --nnps ll, no cache), with h fixed as it is here.
    nnps = LinkedListNNPS(
        dim=3,
        particles=arrays,
        radius_scale=kernel.radius_scale,
        domain=domain,
        fixed_h=True,
        cache=args.cache_nnps,
    )
    a_eval.set_nnps(nnps)
    integrator.set_nnps(nnps)
    integrator.set_fixed_h(True)

    t = 0.0
    for _ in range(args.warmup):
        integrator.step(t, dt)
        t += dt
    started = time.perf_counter()
    for _ in range(args.steps):
        integrator.step(t, dt)
        t += dt
    elapsed = time.perf_counter() - started

    # The state after warmup + steps, to compare with surf-sim's diagnostics.csv at that step
    # (ghost copies of the periodic seam excluded).
    real = fluid.tag == 0
    speed2 = (fluid.u**2 + fluid.v**2 + fluid.w**2)[real]
    rho = fluid.rho[real]
    finite = bool(np.isfinite(rho).all() and np.isfinite(speed2).all())
    print(
        json.dumps(
            {
                "code": "pysph",
                "openmp": args.openmp,
                "threads": int(os.environ.get("OMP_NUM_THREADS", "0")) if args.openmp else 1,
                "fluid": int(fluid.get_number_of_particles(real=True)),
                "wall": int(wall.get_number_of_particles(real=True)),
                "dt": dt,
                "warmup": args.warmup,
                "steps": args.steps,
                "s_per_step": elapsed / args.steps,
                "finite": finite,
                "kinetic_energy": float(0.5 * np.sum(fluid.m[real] * speed2)),
                "max_density_error": float(np.max(np.abs(rho / rho0 - 1.0))),
                "max_speed": float(np.sqrt(np.max(speed2))),
            }
        )
    )


if __name__ == "__main__":
    main()
