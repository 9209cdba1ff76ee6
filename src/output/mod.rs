//! Writers for frames (VTK XML, read by ParaView and meshio) and diagnostics (CSV).

mod vtk;

pub use vtk::{embed_3d, write_pvd, write_vtu};
