//! The scene overrides every scene-running command takes: `--profile` and `--set`.

use clap::{Args, ValueEnum};

/// A numerics profile (docs/accuracy.md): `robust` is the board scenes' default, the one the
/// accuracy front chose; `paper` is the paper's equations (plus the artificial viscosity a
/// board scene needs under them, its `[numerics.paper]` table).
#[derive(Clone, Copy, ValueEnum)]
pub enum ProfileArg {
    Paper,
    Robust,
}

#[derive(Args, Clone, Default)]
pub struct Overrides {
    /// The numerics profile, over the scene's (`numerics.profile`); --set keys go over it.
    #[arg(long, value_enum)]
    pub profile: Option<ProfileArg>,
    /// Override a scene value, e.g. --set fluid.h=0.026 (repeatable; values are TOML).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
}

impl Overrides {
    /// The settings in the order they apply: the profile first, then every --set.
    pub fn settings(&self) -> Vec<String> {
        let profile = self.profile.map(|p| {
            let name = p.to_possible_value().expect("no profile is skipped");
            format!("numerics.profile=\"{}\"", name.get_name())
        });
        profile
            .into_iter()
            .chain(self.set.iter().cloned())
            .collect()
    }
}
