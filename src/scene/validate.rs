//! Scene validation: every value against its limit and against the rest of the scene (vector
//! lengths against the dimension, blocks inside the domain, inflows on a face, dt against the
//! CFL limit). The error names the offending key and its limit.

use super::faces::scene_axes;
use super::{BoardConfig, ControlConfig, FluidBlockConfig, Plane, SceneConfig, Shape};
use crate::checks::Limit;
use crate::error::{Result, SimError};

/// `key` must satisfy `limit`.
fn require(key: &str, limit: Limit, x: f64) -> Result<()> {
    limit
        .check(x)
        .map(drop)
        .map_err(|e| SimError::scene(key, e.to_string()))
}

/// A vector of the scene has one component per axis.
fn check_len(key: &str, v: &[f64], n: usize) -> Result<()> {
    if v.len() != n {
        return Err(SimError::scene(
            key,
            format!(
                "expected {n} components (the scene's dimension), got {}",
                v.len()
            ),
        ));
    }
    Ok(())
}

fn check_box(key: &str, min: &[f64], max: &[f64], n: usize) -> Result<()> {
    check_len(&format!("{key}.min"), min, n)?;
    check_len(&format!("{key}.max"), max, n)?;
    for a in 0..n {
        if min[a] > max[a] {
            return Err(SimError::scene(
                format!("{key}.max"),
                format!("axis {a}: max {} must be >= min {}", max[a], min[a]),
            ));
        }
    }
    Ok(())
}

/// A shape's vectors against the dimension, its radius, circles in 2D and spheres in 3D.
fn validate_shape(key: &str, shape: &Shape, n: usize) -> Result<()> {
    let (centre, radius, dimension) = match shape {
        Shape::Box { min, max, .. } => return check_box(key, min, max, n),
        Shape::Circle { centre, radius, .. } => (centre, *radius, 2),
        Shape::Sphere { centre, radius, .. } => (centre, *radius, 3),
    };
    if n != dimension {
        let other = if n == 2 { "circle" } else { "sphere" };
        return Err(SimError::scene(
            format!("{key}.kind"),
            format!("a {n}D scene's round shape is kind = \"{other}\""),
        ));
    }
    check_len(&format!("{key}.centre"), centre, n)?;
    require(&format!("{key}.radius"), Limit::Positive, radius)
}

impl SceneConfig {
    /// Checks every value; the error names the key and the limit.
    pub fn validate(&self) -> Result<()> {
        self.validate_header()?;
        self.validate_fluid()?;
        self.validate_time()?;
        self.validate_domain()?;
        self.check_point_budget()?;
        self.validate_fluid_blocks()?;
        self.validate_walls()?;
        self.validate_inflows()?;
        self.validate_numerics()?;
        self.validate_probes()?;
        if let Some(b) = &self.board {
            self.validate_board(b)?;
        }
        if let Some(c) = &self.control {
            self.validate_control(c)?;
        }
        self.validate_cfl()
    }

    fn validate_header(&self) -> Result<()> {
        let n = self.dimension;
        if n != 2 && n != 3 {
            return Err(SimError::scene(
                "dimension",
                format!("must be 2 or 3, got {n}"),
            ));
        }
        if self.name.trim().is_empty() {
            return Err(SimError::scene("name", "must not be empty"));
        }
        if n == 3 && self.plane != Plane::Xy {
            return Err(SimError::scene("plane", "only 2D scenes choose a plane"));
        }
        Ok(())
    }

    fn validate_fluid(&self) -> Result<()> {
        let f = &self.fluid;
        require("fluid.rho0", Limit::Positive, f.rho0)?;
        require("fluid.speed_of_sound", Limit::Positive, f.speed_of_sound)?;
        require("fluid.h", Limit::Positive, f.h)?;
        require("fluid.spacing", Limit::Positive, f.spacing)?;
        if !(f.gamma.is_finite() && f.gamma >= 1.0) {
            return Err(SimError::scene(
                "fluid.gamma",
                format!("must be >= 1, got {}", f.gamma),
            ));
        }
        if let Some(m) = f.mass {
            require("fluid.mass", Limit::Positive, m)?;
        }
        if f.h < 0.5 * f.spacing || f.h > 4.0 * f.spacing {
            return Err(SimError::scene(
                "fluid.h",
                format!(
                    "must lie in [0.5, 4] x spacing ({}); got h = {}",
                    f.spacing, f.h
                ),
            ));
        }
        Ok(())
    }

    fn validate_time(&self) -> Result<()> {
        let t = &self.time;
        require("time.dt", Limit::Positive, t.dt)?;
        require("time.end", Limit::NonNegative, t.end)?;
        check_len("time.gravity", &t.gravity, self.dimension)?;
        require("time.gravity_ramp", Limit::NonNegative, t.gravity_ramp)
    }

    fn validate_domain(&self) -> Result<()> {
        let (n, d, f) = (self.dimension, &self.domain, &self.fluid);
        check_box("domain", &d.min, &d.max, n)?;
        for a in 0..n {
            if d.max[a] <= d.min[a] {
                return Err(SimError::scene(
                    "domain.max",
                    format!("axis {a}: max must be > min"),
                ));
            }
        }
        if !d.periodic.is_empty() && d.periodic.len() != n {
            return Err(SimError::scene(
                "domain.periodic",
                format!(
                    "expected {n} flags (one per axis), got {}",
                    d.periodic.len()
                ),
            ));
        }
        for a in (0..n).filter(|&a| self.is_periodic(a)) {
            let len = d.max[a] - d.min[a];
            if len < 6.0 * f.h {
                return Err(SimError::scene(
                    "domain.periodic",
                    format!(
                        "periodic axis {a} is {len} long; it must be at least 6h = {}",
                        6.0 * f.h
                    ),
                ));
            }
            let cells = len / f.spacing;
            if (cells - cells.round()).abs() > 1e-6 {
                return Err(SimError::scene(
                    "domain.periodic",
                    format!(
                        "periodic axis {a} length {len} must be a whole number of spacings ({})",
                        f.spacing
                    ),
                ));
            }
        }
        for (k, face) in self.open_faces()?.into_iter().enumerate() {
            if self.is_periodic(face.axis) {
                return Err(SimError::scene(
                    format!("domain.open_faces[{k}]"),
                    format!("face `{}` is on a periodic axis", self.domain.open_faces[k]),
                ));
            }
        }
        Ok(())
    }

    fn validate_fluid_blocks(&self) -> Result<()> {
        let (n, d) = (self.dimension, &self.domain);
        if self.fluid_blocks.is_empty() {
            return Err(SimError::scene(
                "fluid_blocks",
                "the scene has no fluid: give at least one [[fluid_blocks]]",
            ));
        }
        let mut fluid_points = 0usize;
        for (k, b) in self.fluid_blocks.iter().enumerate() {
            let key = format!("fluid_blocks[{k}]");
            self.validate_fluid_block(&key, b)?;
            for a in 0..n {
                let tol = 1e-9 * (d.max[a] - d.min[a]);
                if b.min[a] < d.min[a] - tol || b.max[a] > d.max[a] + tol {
                    return Err(SimError::scene(
                        format!("{key}.min"),
                        format!(
                            "fluid points must start inside the domain: axis {a} spans [{}, {}] but the domain is [{}, {}]",
                            b.min[a], b.max[a], d.min[a], d.max[a]
                        ),
                    ));
                }
            }
            fluid_points += b.point_count(self.fluid.spacing);
        }
        if fluid_points == 0 {
            return Err(SimError::scene(
                "fluid_blocks",
                format!(
                    "the fluid blocks hold no lattice point at spacing {}",
                    self.fluid.spacing
                ),
            ));
        }
        Ok(())
    }

    /// A block's box, its velocity field, shapes and hydrostatic start.
    fn validate_fluid_block(&self, key: &str, b: &FluidBlockConfig) -> Result<()> {
        let n = self.dimension;
        check_box(key, &b.min, &b.max, n)?;
        if let Some(v) = &b.velocity {
            check_len(&format!("{key}.velocity"), v, n)?;
        }
        if let Some(g) = &b.velocity_gradient {
            if g.len() != n {
                return Err(SimError::scene(
                    format!("{key}.velocity_gradient"),
                    format!("expected {n} rows (an n x n matrix), got {}", g.len()),
                ));
            }
            for (i, row) in g.iter().enumerate() {
                check_len(&format!("{key}.velocity_gradient[{i}]"), row, n)?;
            }
        }
        if let Some(o) = &b.velocity_origin {
            check_len(&format!("{key}.velocity_origin"), o, n)?;
        }
        for (i, shape) in b.shapes.iter().enumerate() {
            validate_shape(&format!("{key}.shapes[{i}]"), shape, n)?;
        }
        if b.hydrostatic {
            let g = -self.time.gravity[self.y_axis()];
            if Limit::Positive.check(g).is_err() {
                return Err(SimError::scene(
                    format!("{key}.hydrostatic"),
                    format!(
                        "needs gravity pointing down along y, got time.gravity = {:?}",
                        &*self.time.gravity
                    ),
                ));
            }
            if self.time.gravity_ramp > 0.0 {
                return Err(SimError::scene(
                    format!("{key}.hydrostatic"),
                    "the start carries the full gravity's pressure: needs time.gravity_ramp = 0",
                ));
            }
        }
        Ok(())
    }

    fn validate_walls(&self) -> Result<()> {
        let n = self.dimension;
        for (k, w) in self.walls.iter().enumerate() {
            check_box(&format!("walls[{k}]"), &w.min, &w.max, n)?;
            if let Some(v) = &w.velocity {
                check_len(&format!("walls[{k}].velocity"), v, n)?;
            }
        }
        Ok(())
    }

    fn validate_probes(&self) -> Result<()> {
        let d = &self.domain;
        for (k, probe) in self.probes.iter().enumerate() {
            let key = format!("probes[{k}]");
            let name = &probe.name;
            if name.is_empty() || name.contains([',', '"', '\n']) {
                return Err(SimError::scene(
                    format!("{key}.name"),
                    format!("must be non-empty, without commas, quotes or newlines (a CSV column), got {name:?}"),
                ));
            }
            if self.probes[..k].iter().any(|other| &other.name == name) {
                return Err(SimError::scene(
                    format!("{key}.name"),
                    format!("`{name}` is used by an earlier probe: names must be unique"),
                ));
            }
            let ends = [
                ("position", Some(&probe.position)),
                ("to", probe.to.as_ref()),
            ];
            for (field, end) in ends {
                let Some(end) = end else { continue };
                check_len(&format!("{key}.{field}"), end, self.dimension)?;
                for (a, &x) in end.iter().enumerate() {
                    if x < d.min[a] || x > d.max[a] {
                        return Err(SimError::scene(
                            format!("{key}.{field}"),
                            format!(
                                "axis {a}: {x} is outside the domain [{}, {}]",
                                d.min[a], d.max[a]
                            ),
                        ));
                    }
                }
            }
        }
        Ok(())
    }

    fn validate_inflows(&self) -> Result<()> {
        let (n, d) = (self.dimension, &self.domain);
        let faces = self.inflow_faces()?;
        for (k, (inflow, face)) in self.inflows.iter().zip(faces).enumerate() {
            let key = format!("inflows[{k}]");
            if self.is_periodic(face.axis) {
                return Err(SimError::scene(
                    format!("{key}.face"),
                    "an inflow cannot sit on a periodic axis",
                ));
            }
            check_box(&key, &inflow.min, &inflow.max, n)?;
            check_len(&format!("{key}.velocity"), &inflow.velocity, n)?;
            let plane = if face.upper {
                d.max[face.axis]
            } else {
                d.min[face.axis]
            };
            if (inflow.min[face.axis] - plane).abs() > 1e-9
                || (inflow.max[face.axis] - plane).abs() > 1e-9
            {
                return Err(SimError::scene(
                    format!("{key}.min"),
                    format!(
                        "min and max on the face axis must both equal the face coordinate {plane}"
                    ),
                ));
            }
            if inflow.velocity[face.axis] * face.inward_sign() <= 0.0 {
                return Err(SimError::scene(
                    format!("{key}.velocity"),
                    "must point into the domain",
                ));
            }
            if let Some(l) = inflow.layers {
                let needed = self.support_layers();
                if l < needed {
                    return Err(SimError::scene(
                        format!("{key}.layers"),
                        format!("must cover the kernel support 2h: at least {needed}, got {l}"),
                    ));
                }
            }
        }
        Ok(())
    }

    fn validate_numerics(&self) -> Result<()> {
        let nm = &self.numerics;
        require(
            "numerics.max_density_error",
            Limit::Positive,
            nm.max_density_error,
        )?;
        for (key, x, max, off) in [
            (
                "artificial_viscosity",
                nm.artificial_viscosity,
                1.0,
                "the paper's inviscid scheme",
            ),
            (
                "density_diffusion",
                nm.density_diffusion,
                1.0,
                "the paper's continuity",
            ),
            ("shifting", nm.shifting, 10.0, "the paper's drift"),
        ] {
            if !(x.is_finite() && (0.0..=max).contains(&x)) {
                return Err(SimError::scene(
                    format!("numerics.{key}"),
                    format!("must lie in [0, {max}] (0: off, {off}), got {x}"),
                ));
            }
        }
        Limit::NonNegative
            .check(nm.ghost_removal_distance)
            .map_err(|e| {
                SimError::scene(
                    "numerics.ghost_removal_distance",
                    format!("{e} (in units of h)"),
                )
            })?;
        require("output.every", Limit::Positive, self.output.every)
    }

    fn validate_board(&self, b: &BoardConfig) -> Result<()> {
        let (n, spacing) = (self.dimension, self.fluid.spacing);
        if n == 2 && self.plane != Plane::Yz {
            return Err(SimError::scene(
                "plane",
                "a 2D scene with a board must lie in the \"yz\" plane (the board rotates about x)",
            ));
        }
        check_len("board.size", &b.size, n)?;
        check_len("board.centre", &b.centre, n)?;
        for (a, &s) in b.size.iter().enumerate() {
            if s < spacing {
                return Err(SimError::scene(
                    "board.size",
                    format!("axis {a}: must be at least one spacing ({spacing}), got {s}"),
                ));
            }
        }
        let axes = scene_axes(n, self.plane);
        for a in 0..n {
            let (lo, hi) = (self.domain.min[a], self.domain.max[a]);
            if b.size[a] > hi - lo {
                return Err(SimError::scene(
                    "board.size",
                    format!(
                        "{:?}: {} is longer than the domain ({} across)",
                        axes[a],
                        b.size[a],
                        hi - lo
                    ),
                ));
            }
            if !(lo < b.centre[a] && b.centre[a] < hi) {
                return Err(SimError::scene(
                    "board.centre",
                    format!(
                        "{:?}: {} lies outside the domain ({lo}, {hi})",
                        axes[a], b.centre[a]
                    ),
                ));
            }
        }
        require("board.density", Limit::Positive, b.density)?;
        require("board.tolerance", Limit::Positive, b.tolerance)?;
        if b.max_iterations == 0 {
            return Err(SimError::scene("board.max_iterations", "must be >= 1"));
        }
        require("board.release_time", Limit::NonNegative, b.release_time)
    }

    fn validate_control(&self, c: &ControlConfig) -> Result<()> {
        if self.board.is_none() {
            return Err(SimError::scene(
                "control",
                "a [control] section needs a [board]",
            ));
        }
        require("control.surfer_weight", Limit::NonNegative, c.surfer_weight)?;
        require("control.sigma", Limit::NonNegative, c.sigma)?;
        for (key, v) in [
            ("control.theta_max", c.theta_max),
            ("control.target_z", c.target_z),
            ("control.target_v", c.target_v),
            ("control.theta_tilde", c.theta_tilde),
            ("control.external_t", c.external_t),
        ] {
            require(key, Limit::Finite, v)?;
        }
        check_len("control.contact_1", &c.contact_1, self.dimension)?;
        check_len("control.contact_2", &c.contact_2, self.dimension)?;
        if c.poles.len() != 3 {
            return Err(SimError::scene(
                "control.poles",
                format!("expected 3 poles, got {}", c.poles.len()),
            ));
        }
        for &p in &c.poles {
            Limit::Negative.check(p).map_err(|e| {
                SimError::scene(
                    "control.poles",
                    format!("every pole {e} (a stable closed loop)"),
                )
            })?;
        }
        require("control.mu", Limit::NonZero, c.mu)
    }

    fn validate_cfl(&self) -> Result<()> {
        let (t, limit) = (&self.time, self.cfl_dt());
        if let Some(a) = &t.adaptive {
            if self.board.is_some() {
                return Err(SimError::scene(
                    "time.adaptive",
                    "a board scene counts its control interval and episodes in steps of a fixed dt: remove [time.adaptive] or the [board]",
                ));
            }
            for (name, value) in [
                ("time.adaptive.cfl", a.cfl),
                ("time.adaptive.force", a.force),
            ] {
                if !(value.is_finite() && value > 0.0 && value <= 1.0) {
                    return Err(SimError::scene(
                        name,
                        format!("must be in (0, 1], got {value}"),
                    ));
                }
            }
            // dt is only the largest step: the criteria bound every step.
            return Ok(());
        }
        if t.dt > limit && !t.allow_dt_above_cfl {
            return Err(SimError::scene(
                "time.dt",
                format!(
                    "dt = {} exceeds the CFL limit 0.25 h / (c + |u|max) = {limit:.3e}; lower it or set time.allow_dt_above_cfl = true",
                    t.dt
                ),
            ));
        }
        Ok(())
    }
}
