//! Writers for frames (VTK XML, read by ParaView and meshio), diagnostics (CSV) and pressure
//! probes (CSV).

pub mod probes;
mod vtk;

pub use probes::Probes;
pub use vtk::{write_pvd, write_vtu};
