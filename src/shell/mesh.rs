//! The structured (u, theta) triangulation and its edge connectivity.
//!
//! Vertices sit on a regular grid in coordinate space: `nu` across the width (odd, so a
//! vertex row lies on the midline u = 0) and `nt` along the ribbon. Each grid cell is split
//! by a diagonal that alternates with the cell's parity, so the mesh has no preferred shear
//! direction. For a closed ring the last column of cells wraps onto the first (`nt` even
//! keeps the alternation consistent across the seam). Faces are counter-clockwise in
//! (u, theta), so the face normal of the flat arc is +z.

/// A triangulated coordinate domain with the connectivity the mid-edge bending model needs.
#[derive(Debug, Clone, PartialEq)]
pub struct Mesh {
    /// Vertices across the width.
    pub nu: usize,
    /// Vertices along the ribbon.
    pub nt: usize,
    /// Periodic in the second coordinate.
    pub closed: bool,
    /// (u, second coordinate) of each vertex: theta in radians for an arc, arclength in mm
    /// for a straight strip.
    pub coords: Vec<[f64; 2]>,
    /// Vertex indices, counter-clockwise in coordinate space.
    pub faces: Vec<[usize; 3]>,
    /// Each edge's end points in the order its first face traverses it.
    pub edges: Vec<[usize; 2]>,
    /// The edge's first and second face (`NONE` on a boundary edge).
    pub edge_faces: Vec<[usize; 2]>,
    /// For each face and local edge i (opposite local vertex i): the edge index.
    pub face_edges: Vec<[usize; 3]>,
    /// For each face and local edge i: the vertex across that edge (`NONE` on the boundary).
    pub face_opposite: Vec<[usize; 3]>,
    /// For each face and local edge i: true when this face is the edge's first face.
    pub face_first: Vec<[bool; 3]>,
}

/// Marks an absent neighbour.
pub(crate) const NONE: usize = usize::MAX;

impl Mesh {
    /// A grid mesh over `u in [u0, u1]` (nu vertices) and `s in [s0, s1]` (nt vertices; for a
    /// closed ring `s1` is identified with `s0` and only `nt` distinct columns exist).
    pub fn grid(nu: usize, nt: usize, u_range: [f64; 2], s_range: [f64; 2], closed: bool) -> Mesh {
        assert!(nu >= 2 && nt >= 2, "grid needs at least 2 x 2 vertices");
        let ds = if closed {
            (s_range[1] - s_range[0]) / nt as f64
        } else {
            (s_range[1] - s_range[0]) / (nt - 1) as f64
        };
        let du = (u_range[1] - u_range[0]) / (nu - 1) as f64;
        let us: Vec<f64> = (0..nu).map(|i| u_range[0] + i as f64 * du).collect();
        let ss: Vec<f64> = (0..nt).map(|j| s_range[0] + j as f64 * ds).collect();
        Self::tensor(&us, &ss, closed)
    }

    /// A structured mesh on the tensor product of increasing knots `us` (across) and `ss`
    /// (along; for a closed ring the last column of cells joins `ss`'s last knot to its
    /// first, one period on). The cells are split by the same alternating diagonals as
    /// [`Mesh::grid`], whatever the spacing, so a graded mesh keeps the grid's symmetry.
    pub fn tensor(us: &[f64], ss: &[f64], closed: bool) -> Mesh {
        let (nu, nt) = (us.len(), ss.len());
        assert!(nu >= 2 && nt >= 2, "grid needs at least 2 x 2 vertices");
        let mut coords = Vec::with_capacity(nu * nt);
        for &s in ss {
            for &u in us {
                coords.push([u, s]);
            }
        }
        let id = |i: usize, j: usize| (j % nt) * nu + i;
        let cells_t = if closed { nt } else { nt - 1 };
        let mut faces = Vec::with_capacity(2 * (nu - 1) * cells_t);
        for j in 0..cells_t {
            for i in 0..nu - 1 {
                let (v00, v10, v01, v11) = (id(i, j), id(i + 1, j), id(i, j + 1), id(i + 1, j + 1));
                if (i + j) % 2 == 0 {
                    faces.push([v00, v10, v11]);
                    faces.push([v00, v11, v01]);
                } else {
                    faces.push([v00, v10, v01]);
                    faces.push([v10, v11, v01]);
                }
            }
        }
        Self::from_faces(nu, nt, closed, coords, faces)
    }

    /// Build the edge connectivity of a face list. Edges are numbered in order of first
    /// appearance, so the numbering is deterministic.
    pub(crate) fn from_faces(
        nu: usize,
        nt: usize,
        closed: bool,
        coords: Vec<[f64; 2]>,
        faces: Vec<[usize; 3]>,
    ) -> Mesh {
        let mut index = std::collections::BTreeMap::new();
        let mut edges = Vec::new();
        let mut edge_faces: Vec<[usize; 2]> = Vec::new();
        let mut face_edges = vec![[NONE; 3]; faces.len()];
        let mut face_first = vec![[true; 3]; faces.len()];
        for (f, tri) in faces.iter().enumerate() {
            for i in 0..3 {
                let (a, b) = (tri[(i + 1) % 3], tri[(i + 2) % 3]);
                let key = (a.min(b), a.max(b));
                match index.get(&key) {
                    None => {
                        index.insert(key, edges.len());
                        face_edges[f][i] = edges.len();
                        edges.push([a, b]);
                        edge_faces.push([f, NONE]);
                    }
                    Some(&e) => {
                        face_edges[f][i] = e;
                        face_first[f][i] = false;
                        edge_faces[e][1] = f;
                    }
                }
            }
        }
        let mut face_opposite = vec![[NONE; 3]; faces.len()];
        for f in 0..faces.len() {
            for i in 0..3 {
                let e = face_edges[f][i];
                let other = if face_first[f][i] {
                    edge_faces[e][1]
                } else {
                    edge_faces[e][0]
                };
                if other != NONE {
                    let [a, b] = edges[e];
                    face_opposite[f][i] = faces[other]
                        .iter()
                        .copied()
                        .find(|&v| v != a && v != b)
                        .unwrap_or(NONE);
                }
            }
        }
        Mesh {
            nu,
            nt,
            closed,
            coords,
            faces,
            edges,
            edge_faces,
            face_edges,
            face_opposite,
            face_first,
        }
    }

    /// The number of vertices.
    pub fn vertex_count(&self) -> usize {
        self.coords.len()
    }

    /// Vertex index of grid node (i across, j along).
    pub fn vertex(&self, i: usize, j: usize) -> usize {
        (j % self.nt) * self.nu + i
    }
}

/// Grid resolution (cells across, cells along) for a domain of width `w` and length `l`:
/// near-square cells, an even number across (so the midline is a vertex row), and about
/// `target_triangles` faces, or cells of side `mesh_size_mm` when given. `min_across` cells
/// across at least (0: no minimum): the columns are then fewer, so the faces stay about
/// `target_triangles`; a given `mesh_size_mm` is kept as it is.
pub fn resolution(
    width_mm: f64,
    length_mm: f64,
    target_triangles: usize,
    mesh_size_mm: Option<f64>,
    min_across: usize,
    closed: bool,
) -> (usize, usize) {
    let across_exact = match mesh_size_mm {
        Some(h) => width_mm / h,
        None => (0.5 * target_triangles as f64 * width_mm / length_mm)
            .sqrt()
            .max(min_across as f64),
    };
    let across = (2.0 * (0.5 * across_exact).ceil()).max(2.0) as usize;
    let along_exact = match mesh_size_mm {
        Some(h) => length_mm / h,
        None => target_triangles as f64 / (2.0 * across as f64),
    };
    let mut along = along_exact.round().max(if closed { 4.0 } else { 2.0 }) as usize;
    if closed && along % 2 == 1 {
        along += 1;
    }
    (across, along)
}

/// The cell sides (across the width, along the midline) in mm of the grid [`resolution`]
/// builds for these settings.
pub fn cell_size_mm(
    width_mm: f64,
    length_mm: f64,
    target_triangles: usize,
    mesh_size_mm: Option<f64>,
    min_across: usize,
    closed: bool,
) -> (f64, f64) {
    let (across, along) = resolution(
        width_mm,
        length_mm,
        target_triangles,
        mesh_size_mm,
        min_across,
        closed,
    );
    (width_mm / across as f64, length_mm / along as f64)
}
