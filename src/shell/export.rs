//! Mesh files: ASCII PLY with per-face energy densities (MeshLab and ParaView read face
//! properties) and Wavefront OBJ. Numbers use Rust's shortest round-trip formatting, so the
//! same mesh always gives the same bytes.

use super::ActuatedMesh;
use std::fmt::Write;

/// ASCII PLY: vertices (x, y, z as double), faces with `stretching_density` and
/// `bending_density` (E_S and t^2/3 E_B per unit reference area).
pub fn ply(mesh: &ActuatedMesh, comment: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "ply\nformat ascii 1.0\ncomment {comment}");
    let _ = writeln!(
        s,
        "element vertex {}\nproperty double x\nproperty double y\nproperty double z",
        mesh.positions.len()
    );
    let _ = writeln!(
        s,
        "element face {}\nproperty list uchar int vertex_indices\nproperty double stretching_density\nproperty double bending_density\nend_header",
        mesh.faces.len()
    );
    for p in &mesh.positions {
        let _ = writeln!(s, "{} {} {}", p[0], p[1], p[2]);
    }
    for (f, t) in mesh.faces.iter().enumerate() {
        let _ = writeln!(
            s,
            "3 {} {} {} {} {}",
            t[0], t[1], t[2], mesh.stretching_density[f], mesh.bending_density[f]
        );
    }
    s
}

/// Wavefront OBJ (1-based face indices).
pub fn obj(mesh: &ActuatedMesh, comment: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# {comment}");
    for p in &mesh.positions {
        let _ = writeln!(s, "v {} {} {}", p[0], p[1], p[2]);
    }
    for t in &mesh.faces {
        let _ = writeln!(s, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    s
}
