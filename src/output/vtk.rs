//! VTK XML UnstructuredGrid (.vtu) frames of points with vertex cells, and a .pvd time series.

use crate::dim::{Dim, Vector};
use crate::error::{Result, SimError};
use crate::fluid::Tait;
use crate::particles::Particles;
use crate::scene::Plane;
use std::fmt::Write as _;
use std::path::Path;

/// A point of a `D`-dimensional scene in 3D: 2D scenes sit in their plane.
pub fn embed_3d<V: Vector>(v: V, n: usize, plane: Plane) -> [f64; 3] {
    if n == 3 {
        [v.comp(0), v.comp(1), v.comp(2)]
    } else {
        match plane {
            Plane::Xy => [v.comp(0), v.comp(1), 0.0],
            Plane::Yz => [0.0, v.comp(0), v.comp(1)],
        }
    }
}

/// Writes every point with velocity, density, pressure and kind as point data.
pub fn write_vtu<D: Dim>(path: &Path, p: &Particles<D>, eos: &Tait, plane: Plane) -> Result<()> {
    let n = p.len();
    let mut s = String::with_capacity(n * 120 + 1024);
    s.push_str("<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n<UnstructuredGrid>\n");
    let _ = writeln!(s, "<Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{n}\">");
    s.push_str("<PointData Scalars=\"density\" Vectors=\"velocity\">\n");
    s.push_str("<DataArray type=\"Float64\" Name=\"velocity\" NumberOfComponents=\"3\" format=\"ascii\">\n");
    for v in &p.vel {
        let e = embed_3d(*v, D::N, plane);
        let _ = writeln!(s, "{} {} {}", e[0], e[1], e[2]);
    }
    s.push_str("</DataArray>\n<DataArray type=\"Float64\" Name=\"density\" format=\"ascii\">\n");
    for r in &p.rho {
        let _ = writeln!(s, "{r}");
    }
    s.push_str("</DataArray>\n<DataArray type=\"Float64\" Name=\"pressure\" format=\"ascii\">\n");
    for r in &p.rho {
        let _ = writeln!(s, "{}", eos.pressure(*r));
    }
    s.push_str("</DataArray>\n<DataArray type=\"UInt8\" Name=\"kind\" format=\"ascii\">\n");
    for k in &p.kind {
        let _ = writeln!(s, "{}", *k as u8);
    }
    s.push_str("</DataArray>\n</PointData>\n<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n");
    for x in &p.pos {
        let e = embed_3d(*x, D::N, plane);
        let _ = writeln!(s, "{} {} {}", e[0], e[1], e[2]);
    }
    s.push_str("</DataArray>\n</Points>\n<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n");
    for i in 0..n {
        let _ = writeln!(s, "{i}");
    }
    s.push_str("</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n");
    for i in 0..n {
        let _ = writeln!(s, "{}", i + 1);
    }
    s.push_str("</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n");
    for _ in 0..n {
        s.push_str("1\n"); // VTK_VERTEX
    }
    s.push_str("</DataArray>\n</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n");
    std::fs::write(path, s).map_err(|e| SimError::io(format!("writing {}", path.display()), e))
}

/// A ParaView collection listing `(time, file name)` frames.
pub fn write_pvd(path: &Path, frames: &[(f64, String)]) -> Result<()> {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n",
    );
    for (t, f) in frames {
        let _ = writeln!(s, "<DataSet timestep=\"{t}\" part=\"0\" file=\"{f}\"/>");
    }
    s.push_str("</Collection>\n</VTKFile>\n");
    std::fs::write(path, s).map_err(|e| SimError::io(format!("writing {}", path.display()), e))
}
