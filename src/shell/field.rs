//! Reference fields sampled in cells of the coordinate domain: `n_u` equal bands across
//! the width by `n_theta` equal bins along the ribbon, each cell holding the curvature a
//! measured toolpath programs, the direction of its lines, and the mid-surface's in-plane
//! strain. They replace eq. abbb's uniform tensors face by face: bbar = kappa d d^T, with d
//! the unit line direction at angle `line_rad` from the radial, and abar = (I + E)^2 diag(1,
//! (R+u)^2) with E the strain tensor in the (radial, hoop) frame. A single theta bin is a
//! field of r only.
//!
//! Between cell centres every field is interpolated bilinearly; beyond the outermost
//! centres it is held (across the width, and along an open arc), and it wraps round a
//! closed ring, so a face samples the cell its centroid falls in without steps at the cell
//! edges. The line direction is interpolated as its doubled angle (a line has no sense).

/// Most bands across the width a field holds.
pub const TABLE_BANDS: usize = 32;

/// Most bins along the ribbon a field holds.
pub const FIELD_BINS: usize = 720;

/// The reference fields of one cell.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Cell {
    /// Curvature along the line direction (eq. abbb's kappa, bent along d).
    pub kappa_per_mm: f64,
    /// Angle of the lines from the radial direction, towards increasing theta (rad).
    pub line_rad: f64,
    /// Mid-surface strain along u: abar's radial entry becomes (1 + e_r)^2.
    pub radial_strain: f64,
    /// Mid-surface strain along the ribbon: abar's hoop entry becomes (1 + e_h)^2 (R + u)^2.
    pub hoop_strain: f64,
    /// Mid-surface shear strain between the radial and hoop directions (lines at an angle
    /// shrink along themselves, not along r or theta).
    pub shear_strain: f64,
}

impl Cell {
    /// The in-plane strain tensor `[e_r, e_h, e_rh]`.
    pub fn strain(&self) -> [f64; 3] {
        [self.radial_strain, self.hoop_strain, self.shear_strain]
    }
}

/// Fields in `n_u` x `n_theta` equal cells over `u_mm` x `theta_rad`.
#[derive(Debug, Clone, PartialEq)]
pub struct ReferenceField {
    /// Inner end of the first band and outer end of the last (coordinate u).
    pub u_mm: [f64; 2],
    /// The theta range the bins cover: an arc's `[-theta0/2, theta0/2]`, a ring's one
    /// period `[0, 2 pi]`.
    pub theta_rad: [f64; 2],
    /// Whether theta wraps (a closed ring).
    pub closed: bool,
    /// Bands across the width (1..=[`TABLE_BANDS`]).
    pub n_u: usize,
    /// Bins along the ribbon (1..=[`FIELD_BINS`]).
    pub n_theta: usize,
    /// Cell (band j, bin k) at `k * n_u + j`.
    pub cells: Vec<Cell>,
}

impl ReferenceField {
    /// Fields of `cells` (band-major within each bin: `k * n_u + j`), `n_u` bands across.
    /// Counts are clamped to what the field holds and missing cells are zero.
    pub fn new(
        u_mm: [f64; 2],
        theta_rad: [f64; 2],
        closed: bool,
        n_u: usize,
        cells: Vec<Cell>,
    ) -> Self {
        let n_u = n_u.clamp(1, TABLE_BANDS);
        let n_theta = (cells.len() / n_u).clamp(1, FIELD_BINS);
        let mut cells = cells;
        cells.resize(n_u * n_theta, Cell::default());
        ReferenceField {
            u_mm,
            theta_rad,
            closed,
            n_u,
            n_theta,
            cells,
        }
    }

    /// A field of u only (one bin along the ribbon, radial lines, no shear): each band's
    /// curvature and its radial and hoop strain.
    pub fn radial(u_mm: [f64; 2], kappa: &[f64], radial: &[f64], hoop: &[f64]) -> Self {
        let at = |v: &[f64], j: usize| v.get(j).copied().unwrap_or(0.0);
        let cells = (0..kappa.len().clamp(1, TABLE_BANDS))
            .map(|j| Cell {
                kappa_per_mm: at(kappa, j),
                radial_strain: at(radial, j),
                hoop_strain: at(hoop, j),
                ..Cell::default()
            })
            .collect::<Vec<_>>();
        let n = cells.len();
        Self::new(u_mm, [0.0, 1.0], false, n, cells)
    }

    /// This field with the in-plane strain set to zero (the curvature alone).
    pub fn without_strain(&self) -> Self {
        let mut f = self.clone();
        for c in &mut f.cells {
            c.radial_strain = 0.0;
            c.hoop_strain = 0.0;
            c.shear_strain = 0.0;
        }
        f
    }

    fn cell(&self, j: usize, k: usize) -> &Cell {
        &self.cells[k * self.n_u + j]
    }

    /// The two neighbouring cell centres and the weight of the second, along u.
    fn across(&self, u_mm: f64) -> (usize, usize, f64) {
        let n = self.n_u;
        let du = (self.u_mm[1] - self.u_mm[0]) / n as f64;
        let x = ((u_mm - self.u_mm[0]) / du - 0.5).clamp(0.0, (n - 1) as f64);
        let i = (x.floor() as usize).min(n - 1);
        if i + 1 >= n {
            return (n - 1, n - 1, 0.0);
        }
        (i, i + 1, x - i as f64)
    }

    /// The same along theta: held beyond an arc's end bins, wrapped round a ring.
    fn along(&self, theta_rad: f64) -> (usize, usize, f64) {
        let n = self.n_theta;
        if n == 1 {
            return (0, 0, 0.0);
        }
        let span = self.theta_rad[1] - self.theta_rad[0];
        let dt = span / n as f64;
        let x = (theta_rad - self.theta_rad[0]) / dt - 0.5;
        if self.closed {
            let x = x.rem_euclid(n as f64);
            let i = (x.floor() as usize).min(n - 1);
            return (i, (i + 1) % n, x - i as f64);
        }
        let x = x.clamp(0.0, (n - 1) as f64);
        let i = (x.floor() as usize).min(n - 1);
        if i + 1 >= n {
            return (n - 1, n - 1, 0.0);
        }
        (i, i + 1, x - i as f64)
    }

    /// The fields at coordinates (u, theta).
    pub fn at(&self, u_mm: f64, theta_rad: f64) -> Cell {
        let (j0, j1, fu) = self.across(u_mm);
        let (k0, k1, ft) = self.along(theta_rad);
        let w = [
            (j0, k0, (1.0 - fu) * (1.0 - ft)),
            (j1, k0, fu * (1.0 - ft)),
            (j0, k1, (1.0 - fu) * ft),
            (j1, k1, fu * ft),
        ];
        let mut out = Cell::default();
        let (mut c2, mut s2) = (0.0, 0.0);
        for (j, k, f) in w {
            if f == 0.0 {
                continue;
            }
            let c = self.cell(j, k);
            out.kappa_per_mm += f * c.kappa_per_mm;
            out.radial_strain += f * c.radial_strain;
            out.hoop_strain += f * c.hoop_strain;
            out.shear_strain += f * c.shear_strain;
            c2 += f * (2.0 * c.line_rad).cos();
            s2 += f * (2.0 * c.line_rad).sin();
        }
        out.line_rad = if s2 == 0.0 { 0.0 } else { 0.5 * s2.atan2(c2) };
        out
    }

    /// The curvature at coordinate u, averaged along the ribbon (what a surface of
    /// revolution sees).
    pub fn kappa_at(&self, u_mm: f64) -> f64 {
        let (j0, j1, fu) = self.across(u_mm);
        let mean = |j: usize| {
            (0..self.n_theta)
                .map(|k| self.cell(j, k).kappa_per_mm)
                .sum::<f64>()
                / self.n_theta as f64
        };
        if fu == 0.0 {
            return mean(j0);
        }
        (1.0 - fu) * mean(j0) + fu * mean(j1)
    }

    /// Whether any cell shrinks, stretches or shears the mid-surface.
    pub fn has_strain(&self) -> bool {
        self.cells
            .iter()
            .any(|c| c.radial_strain != 0.0 || c.hoop_strain != 0.0 || c.shear_strain != 0.0)
    }
}
