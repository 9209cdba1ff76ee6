//! The `[numerics]` section: the scheme's options and the named profiles that set them.
//!
//! A profile (`numerics.profile`) gives every option below a value; a key the scene sets
//! overrides its profile's. A scene may also set keys that apply only under one profile, in a
//! table named after it (`[numerics.paper]`: the board scenes' artificial viscosity, which the
//! paper's scheme needs there and the robust profile does not), so that switching the profile
//! is one setting. The scene is read through [`NumericsToml`] (options absent = `None`) and
//! resolved at once into [`NumericsConfig`], so every reader sees the values in force, and
//! `surf-sim show` prints them.

use crate::kernel::KernelChoice;
use serde::{Deserialize, Serialize};

/// Which velocity the continuity equation (3.9) sees within a leapfrog step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DensityUpdate {
    /// rho(t+tau) = rho(t) + tau drho/dt(r(t), u(t+tau/2)): stable for c tau / h below ~1.
    #[default]
    Staggered,
    /// rho(t+tau) = rho(t) + tau drho/dt(r(t), u(t)) with u(t) from (3.15): unstable
    /// without dissipation; kept to show it.
    Explicit,
}

/// How wall and board points get their density.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum BoundaryDensity {
    /// The paper: rho0, so zero pressure.
    #[default]
    Reference,
    /// Integrated by (3.9), at least rho0.
    Dynamic,
    /// Set every step from the fluid around them by the pressure extrapolation of Adami, Hu &
    /// Adams (2012) (`boundary/adami_walls.rs`; not the paper).
    Adami,
}

/// The arithmetic of the pair sums of (3.9) and (3.11): double precision, the only one (a
/// single-precision mode of the sums was measured slower, and removed). The key stays so that
/// a scene that asks for another is told so, and scenes' TOML (and the digests and snapshots
/// made from it) stay as they were.
#[derive(Clone, Copy, Debug, Default, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Precision {
    #[default]
    F64,
}

impl<'de> Deserialize<'de> for Precision {
    fn deserialize<De: serde::Deserializer<'de>>(d: De) -> Result<Self, De::Error> {
        let name = String::deserialize(d)?;
        if name == "f64" {
            Ok(Precision::F64)
        } else {
            Err(serde::de::Error::custom(format!(
                "numerics.precision = \"{name}\": only \"f64\" is supported"
            )))
        }
    }
}

/// A named set of numerical options.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Profile {
    /// Exactly the paper's scheme: cubic spline, fixed-density walls, no diffusion, no
    /// viscosity, no shifting.
    #[default]
    Paper,
    /// Not the paper: Wendland C2, delta-SPH (delta = 0.1, Fourtakas correction), Adami walls,
    /// no artificial viscosity. Shifting stays off: at the surf scenes' h = spacing it tipped
    /// a spray point of the 2D relaxation over the density bound (docs/accuracy.md).
    Robust,
}

/// The options a profile sets, as they are in force.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProfileValues {
    pub kernel: KernelChoice,
    pub boundary_density: BoundaryDensity,
    pub artificial_viscosity: f64,
    pub density_diffusion: f64,
    pub shifting: f64,
}

impl Profile {
    /// The name a scene writes (`numerics.profile`).
    pub fn name(self) -> &'static str {
        match self {
            Profile::Paper => "paper",
            Profile::Robust => "robust",
        }
    }

    pub fn values(self) -> ProfileValues {
        match self {
            Profile::Paper => ProfileValues {
                kernel: KernelChoice::CubicSpline,
                boundary_density: BoundaryDensity::Reference,
                artificial_viscosity: 0.0,
                density_diffusion: 0.0,
                shifting: 0.0,
            },
            // delta = 0.1: Marrone et al. (2011) and DualSPHysics' default.
            Profile::Robust => ProfileValues {
                kernel: KernelChoice::WendlandC2,
                boundary_density: BoundaryDensity::Adami,
                artificial_viscosity: 0.0,
                density_diffusion: 0.1,
                shifting: 0.0,
            },
        }
    }
}

/// The section in force: the profile's values with the scene's keys over them.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(from = "NumericsToml")]
pub struct NumericsConfig {
    /// The profile the options below started from.
    pub profile: Profile,
    /// Smoothing kernel: "cubic_spline" (the paper's (3.3)) or "wendland_c2" (not the paper).
    pub kernel: KernelChoice,
    /// Density of wall and board points: "reference" (the paper: held at rho0, zero pressure),
    /// "dynamic" (integrated by (3.9) from their fluid neighbours, kept >= rho0, so that they
    /// push back: the dynamic boundary condition of Crespo et al. 2007, DualSPHysics' default)
    /// or "adami" (pressure extrapolated from the fluid, Adami et al. 2012).
    pub boundary_density: BoundaryDensity,
    /// Monaghan's artificial viscosity alpha. Not in the paper (inviscid): 0 = off, the paper's
    /// scheme. A scene that sets it departs from the paper and says why.
    pub artificial_viscosity: f64,
    /// delta of the delta-SPH density diffusion (Molteni & Colagrossi 2009 with the hydrostatic
    /// correction of Fourtakas et al. 2019; `fluid/density_diffusion.rs`). 0 = off, the paper.
    pub density_diffusion: f64,
    /// A of the particle shifting dr = -A h |u| dt grad C (Lind et al. 2012, Skillen et al.
    /// 2013; `fluid/shifting.rs`). 0 = off, the paper.
    pub shifting: f64,
    /// A fluid point with |rho / rho0 - 1| above this stops the run as a blow-up.
    pub max_density_error: f64,
    /// A free-boundary ghost is removed once farther than this outside the domain, in units of
    /// h. The paper: 1 (farther than h). 0 removes a leaving point at once.
    pub ghost_removal_distance: f64,
    /// Points with fewer neighbours (spray, isolated droplets) are exempt from the density
    /// bound; they are still checked for non-finite values and for outrunning the kernel.
    pub density_check_min_neighbours: usize,
    /// Reorder the point arrays by grid cell every step for memory locality.
    pub reorder: bool,
    /// Which velocity the continuity equation (3.9) sees within a step: "staggered" (u(t+tau/2),
    /// stable) or "explicit" (u(t) of (3.15), unstable without dissipation).
    pub density_update: DensityUpdate,
    /// The arithmetic of the pair sums: "f64", the only one.
    pub precision: Precision,
}

/// The options a profile sets, as a scene writes them: each may be absent.
#[derive(Clone, Copy, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct ProfileKeys {
    kernel: Option<KernelChoice>,
    boundary_density: Option<BoundaryDensity>,
    artificial_viscosity: Option<f64>,
    density_diffusion: Option<f64>,
    shifting: Option<f64>,
}

impl ProfileKeys {
    /// These keys where set, `under` where not.
    fn over(self, under: ProfileKeys) -> ProfileKeys {
        ProfileKeys {
            kernel: self.kernel.or(under.kernel),
            boundary_density: self.boundary_density.or(under.boundary_density),
            artificial_viscosity: self.artificial_viscosity.or(under.artificial_viscosity),
            density_diffusion: self.density_diffusion.or(under.density_diffusion),
            shifting: self.shifting.or(under.shifting),
        }
    }
}

/// The section as a scene writes it: the profile's options may be absent.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct NumericsToml {
    #[serde(default)]
    profile: Profile,
    kernel: Option<KernelChoice>,
    boundary_density: Option<BoundaryDensity>,
    artificial_viscosity: Option<f64>,
    density_diffusion: Option<f64>,
    shifting: Option<f64>,
    /// Keys that apply only when `profile = "paper"` (under the section's own).
    #[serde(default)]
    paper: ProfileKeys,
    /// Keys that apply only when `profile = "robust"` (under the section's own).
    #[serde(default)]
    robust: ProfileKeys,
    #[serde(default = "default_max_density_error")]
    max_density_error: f64,
    #[serde(default = "default_ghost_removal")]
    ghost_removal_distance: f64,
    #[serde(default = "default_min_neighbours")]
    density_check_min_neighbours: usize,
    #[serde(default = "default_true")]
    reorder: bool,
    #[serde(default)]
    density_update: DensityUpdate,
    #[serde(default)]
    precision: Precision,
}

fn default_max_density_error() -> f64 {
    0.25
}
fn default_ghost_removal() -> f64 {
    1.0
}
fn default_min_neighbours() -> usize {
    4
}
fn default_true() -> bool {
    true
}

impl From<NumericsToml> for NumericsConfig {
    fn from(t: NumericsToml) -> Self {
        let p = t.profile.values();
        let own = match t.profile {
            Profile::Paper => t.paper,
            Profile::Robust => t.robust,
        };
        let keys = ProfileKeys {
            kernel: t.kernel,
            boundary_density: t.boundary_density,
            artificial_viscosity: t.artificial_viscosity,
            density_diffusion: t.density_diffusion,
            shifting: t.shifting,
        }
        .over(own);
        Self {
            profile: t.profile,
            kernel: keys.kernel.unwrap_or(p.kernel),
            boundary_density: keys.boundary_density.unwrap_or(p.boundary_density),
            artificial_viscosity: keys.artificial_viscosity.unwrap_or(p.artificial_viscosity),
            density_diffusion: keys.density_diffusion.unwrap_or(p.density_diffusion),
            shifting: keys.shifting.unwrap_or(p.shifting),
            max_density_error: t.max_density_error,
            ghost_removal_distance: t.ghost_removal_distance,
            density_check_min_neighbours: t.density_check_min_neighbours,
            reorder: t.reorder,
            density_update: t.density_update,
            precision: t.precision,
        }
    }
}

impl NumericsConfig {
    /// Whether wall points need neighbour lists over the fluid (their density comes from it).
    pub fn walls_see_fluid(&self) -> bool {
        self.boundary_density != BoundaryDensity::Reference
    }
}

impl Default for NumericsConfig {
    fn default() -> Self {
        toml::from_str::<NumericsToml>("")
            .expect("an empty [numerics] is valid")
            .into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(text: &str) -> NumericsConfig {
        toml::from_str::<NumericsConfig>(text).unwrap()
    }

    #[test]
    fn the_paper_profile_is_the_default_and_turns_every_option_off() {
        let n = NumericsConfig::default();
        assert_eq!(n, read("profile = \"paper\""));
        assert_eq!(n.kernel, KernelChoice::CubicSpline);
        assert_eq!(n.boundary_density, BoundaryDensity::Reference);
        assert_eq!(
            (n.artificial_viscosity, n.density_diffusion, n.shifting),
            (0.0, 0.0, 0.0)
        );
    }

    #[test]
    fn explicit_keys_override_the_profile_and_survive_a_round_trip() {
        let n = read("profile = \"robust\"\nshifting = 2.0\nkernel = \"cubic_spline\"");
        assert_eq!(n.kernel, KernelChoice::CubicSpline);
        assert_eq!(n.shifting, 2.0);
        assert_eq!(n.density_diffusion, 0.1);
        assert_eq!(n.boundary_density, BoundaryDensity::Adami);
        assert_eq!(read(&toml::to_string(&n).unwrap()), n);
    }

    #[test]
    fn a_profile_table_applies_only_under_its_profile_and_under_the_sections_own_keys() {
        let scene = "profile = \"robust\"\n[paper]\nartificial_viscosity = 0.03\nshifting = 1.0";
        let robust = read(scene);
        assert_eq!(robust.profile, Profile::Robust);
        assert_eq!(robust.artificial_viscosity, 0.0);
        let paper = read(&scene.replace("\"robust\"", "\"paper\""));
        assert_eq!(paper.kernel, KernelChoice::CubicSpline);
        assert_eq!((paper.artificial_viscosity, paper.shifting), (0.03, 1.0));
        let own = read(&scene.replace("\"robust\"", "\"paper\"\nartificial_viscosity = 0.0"));
        assert_eq!((own.artificial_viscosity, own.shifting), (0.0, 1.0));
        assert!(toml::from_str::<NumericsConfig>("[paper]\nkernal = \"wendland_c2\"").is_err());
    }
}
