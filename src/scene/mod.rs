//! Scenes: every parameter of a run as serde TOML, typed when read and validated before
//! anything is built.
//!
//! - `schema`: the keys and their defaults (`numerics`: the scheme's options and profiles); `faces` and `components`: the typed values they hold.
//! - `validate`: each value against its limit and the rest of the scene.
//! - `derived`: what a scene implies (point mass, CFL limit, its faces on its axes).
//! - `shapes`: the regions fluid blocks may take; `fluid_block`: a block's initial velocity and
//!   density at a point, and where the board carves it; `lattice`: the points of a box.
//! - `time`: durations as step counts.
//!
//! A scene is data: it imports no part of the simulation, which builds itself from a scene
//! (`sim_build`).
//! - `hydraulics`: whether an inflow climbs its slope (the specific-energy estimate).

mod builtin;
mod components;
mod derived;
mod faces;
mod fluid_block;
mod hydraulics;
mod lattice;
mod numerics;
mod schema;
mod shapes;
mod time;
mod validate;

pub use builtin::{builtin_names, builtin_scene_toml, BUILTIN_SCENES};
pub use components::{Components, NonFiniteComponent};
pub use faces::{Axis, DomainFace, Face, Plane, UnknownFace};
pub(crate) use fluid_block::{BodyCarve, InitialDensity};
pub use hydraulics::{crest_estimate, CrestEstimate};
pub use lattice::{lattice_count, lattice_points};
pub use numerics::{
    BoundaryDensity, DensityUpdate, NumericsConfig, Precision, Profile, ProfileValues,
};
pub use schema::{
    AdaptiveStep, BoardConfig, BoardHold, BoxConfig, ControlConfig, ControlMode, DomainConfig,
    FluidBlockConfig, FluidConfig, FootDirection, InflowConfig, OutputConfig, ProbeConfig,
    SceneConfig, TimeConfig, SENSOR_POINTS,
};
pub use shapes::{region_contains, Shape, ShapeOp};
pub use time::steps_for;

use crate::error::{Result, SimError};

impl SceneConfig {
    /// Parses and validates a scene from TOML text.
    pub fn from_toml(text: &str) -> Result<Self> {
        let doc: toml::Table = toml::from_str(text).map_err(|e| SimError::Parse(e.to_string()))?;
        Self::from_table(doc)
    }

    /// A built-in scene by name, or a scene file by path.
    pub fn load(name_or_path: &str) -> Result<Self> {
        Self::load_with(name_or_path, &[])
    }

    /// Like [`SceneConfig::load`], with `key=value` overrides applied first (`fluid.h=0.026`,
    /// `time.gravity=[0.0, -9.81]`); each value is TOML and each key must already exist.
    /// A malformed override is refused under the command line's name for them, `--set`.
    pub fn load_with(name_or_path: &str, overrides: &[String]) -> Result<Self> {
        Self::load_with_named(name_or_path, overrides, "--set")
    }

    /// [`SceneConfig::load_with`], a malformed override refused under `argument`, the name
    /// the caller gave them (the Python envs: `overrides`).
    pub fn load_with_named(
        name_or_path: &str,
        overrides: &[String],
        argument: &str,
    ) -> Result<Self> {
        let text = Self::source_text(name_or_path)?;
        let mut doc: toml::Table =
            toml::from_str(&text).map_err(|e| SimError::Parse(e.to_string()))?;
        for item in overrides {
            apply_override(&mut doc, item, argument)?;
        }
        Self::from_table(doc)
    }

    /// Reads the typed scene from parsed TOML and validates it. A value that does not fit its
    /// type (an unknown key or face, a non-finite component) is refused with its key path,
    /// e.g. `domain.open_faces[0]`.
    fn from_table(doc: toml::Table) -> Result<Self> {
        let scene: SceneConfig = serde_path_to_error::deserialize(doc).map_err(|e| {
            let message = e.inner().message().to_string();
            match e.path().iter().next() {
                Some(_) => SimError::scene(e.path().to_string(), message),
                None => SimError::Parse(message),
            }
        })?;
        scene.validate()?;
        Ok(scene)
    }

    fn source_text(name_or_path: &str) -> Result<String> {
        if let Some(text) = builtin_scene_toml(name_or_path) {
            return Ok(text.to_string());
        }
        let path = std::path::Path::new(name_or_path);
        if path.exists() {
            return std::fs::read_to_string(path)
                .map_err(|e| SimError::io(format!("reading scene file {}", path.display()), e));
        }
        if name_or_path.ends_with(".toml") || name_or_path.contains(std::path::MAIN_SEPARATOR) {
            return Err(SimError::argument(
                "scene",
                format!("scene file `{name_or_path}` does not exist"),
            ));
        }
        Err(SimError::UnknownScene {
            name: name_or_path.to_string(),
            known: builtin_names().join(", "),
        })
    }

    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self).expect("scene configs always serialise")
    }
}

/// Sets `a.b.c=value` in a parsed scene; tables along the path are created on demand, so an
/// optional key (`fluid.mass`) can be set, and unknown keys are still rejected by the schema.
fn apply_override(doc: &mut toml::Table, item: &str, argument: &str) -> Result<()> {
    let (key, value) = item
        .split_once('=')
        .ok_or_else(|| SimError::argument(argument, format!("expected key=value, got `{item}`")))?;
    let key = key.trim();
    let parsed: toml::Table = toml::from_str(&format!("v = {}", value.trim())).map_err(|e| {
        SimError::argument(
            argument,
            format!("`{key}`: value `{value}` is not TOML: {e}"),
        )
    })?;
    let value = parsed["v"].clone();
    let parts: Vec<&str> = key.split('.').collect();
    let mut table = doc;
    for part in &parts[..parts.len() - 1] {
        table = table
            .entry(part.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()))
            .as_table_mut()
            .ok_or_else(|| {
                SimError::argument(argument, format!("`{key}`: `{part}` is not a table"))
            })?;
    }
    table.insert(parts[parts.len() - 1].to_string(), value);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn error_of(overrides: &[&str]) -> SimError {
        let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
        SceneConfig::load_with("surf_flow_2d", &o).unwrap_err()
    }

    fn key_of(e: SimError) -> String {
        match e {
            SimError::Scene { key, .. } => key,
            e => panic!("not a scene error: {e}"),
        }
    }

    #[test]
    fn values_that_do_not_fit_their_type_are_refused_with_their_key_path() {
        let inflow =
            "inflows=[{face=\"q_min\",min=[-0.3,-0.8],max=[-0.12,-0.8],velocity=[0.0,2.5]}]";
        assert_eq!(key_of(error_of(&[inflow])), "inflows[0].face");
        assert_eq!(
            key_of(error_of(&["domain.open_faces=[\"y_min\", 3]"])),
            "domain.open_faces[1]"
        );
        assert_eq!(
            key_of(error_of(&["time.gravity=[0.0, inf]"])),
            "time.gravity"
        );
        assert_eq!(
            key_of(error_of(&["fluid.viscosity=0.001"])),
            "fluid.viscosity"
        );
        let e = SceneConfig::from_toml("dimension = 2").unwrap_err();
        assert!(
            matches!(&e, SimError::Parse(m) if m.contains("missing field `name`")),
            "{e}"
        );
    }

    #[test]
    fn typed_faces_print_as_they_were_written() {
        let text = SceneConfig::load("surf_flow_2d").unwrap().to_toml();
        let doc: toml::Table = toml::from_str(&text).unwrap();
        let faces = doc["domain"]["open_faces"].as_array().unwrap();
        let names: Vec<&str> = faces.iter().map(|f| f.as_str().unwrap()).collect();
        assert_eq!(names, ["y_min", "y_max", "z_min", "z_max"]);
        assert_eq!(doc["inflows"][0]["face"].as_str(), Some("z_min"));
    }
}
