//! The physical problem the shell solves: the paper's curved ribbon (eq. abbb), a strip of
//! mid-radius R and width w over an arc or a closed ring, of thickness t and Poisson ratio
//! nu, with a reference curvature kappa across the width.

use crate::error::{Error, Result};
use crate::theory::latex::LatexCurvature;
use crate::theory::revolution;

/// Angular extent of the ribbon.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Span {
    /// An open arc of opening angle theta0 (radians, in (0, 2 pi)).
    Arc {
        /// theta0, radians.
        opening_rad: f64,
    },
    /// A closed ring (periodic in theta).
    Closed,
}

impl Span {
    /// The angle covered: theta0 for an arc, 2 pi for a ring.
    pub fn angle_rad(&self) -> f64 {
        match *self {
            Span::Arc { opening_rad } => opening_rad,
            Span::Closed => std::f64::consts::TAU,
        }
    }

    /// Whether the ribbon is a closed ring.
    pub fn is_closed(&self) -> bool {
        matches!(self, Span::Closed)
    }
}

/// The reference curvature across the width.
// The table's fixed arrays keep the type `Copy` (no allocation behind a problem); it is
// copied a few times per solve, never per face.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kappa {
    /// Constant kappa (PLA, or the target of a spec).
    Constant(f64),
    /// kappa(r = R + u) of a stretched-latex bilayer.
    Latex(LatexCurvature),
    /// kappa(u) and the mid-surface's in-plane shrink measured band by band (the as-built
    /// reference fields of a toolpath).
    Table(RadialTable),
}

/// Most bands a [`RadialTable`] holds (a fixed array keeps [`Kappa`] `Copy`).
pub const TABLE_BANDS: usize = 32;

/// Reference fields measured in `len` equal bands of u across `[u_lo, u_hi]`: each band's
/// curvature and its mid-surface strain along u (radial) and along the ribbon (hoop).
/// Between band centres the fields are interpolated linearly, beyond the outermost centres
/// they are held, so a face samples the band its centroid falls in without steps at the
/// band edges.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RadialTable {
    /// Inner end of the first band (coordinate u).
    pub u_lo_mm: f64,
    /// Outer end of the last band.
    pub u_hi_mm: f64,
    /// Bands in use (1..=[`TABLE_BANDS`]).
    pub len: usize,
    /// kappa of each band (eq. abbb's bbar = diag(kappa, 0)).
    pub kappa_per_mm: [f64; TABLE_BANDS],
    /// Mid-surface strain along u: abar's radial entry becomes (1 + e_r)^2.
    pub radial_strain: [f64; TABLE_BANDS],
    /// Mid-surface strain along the ribbon: abar's hoop entry becomes (1 + e_h)^2 (R + u)^2.
    pub hoop_strain: [f64; TABLE_BANDS],
}

impl RadialTable {
    /// A table of `kappa` and strains per band, the first `TABLE_BANDS` bands kept.
    pub fn new(u_range_mm: [f64; 2], kappa: &[f64], radial: &[f64], hoop: &[f64]) -> Self {
        let len = kappa.len().clamp(1, TABLE_BANDS);
        let fill = |v: &[f64]| {
            let mut a = [0.0; TABLE_BANDS];
            for (d, s) in a.iter_mut().zip(v.iter()).take(len) {
                *d = *s;
            }
            a
        };
        RadialTable {
            u_lo_mm: u_range_mm[0],
            u_hi_mm: u_range_mm[1],
            len,
            kappa_per_mm: fill(kappa),
            radial_strain: fill(radial),
            hoop_strain: fill(hoop),
        }
    }

    /// `values` (one per band) at coordinate u.
    fn sample(&self, values: &[f64; TABLE_BANDS], u_mm: f64) -> f64 {
        let n = self.len.clamp(1, TABLE_BANDS);
        let du = (self.u_hi_mm - self.u_lo_mm) / n as f64;
        // Position in units of bands, measured from the first band's centre.
        let x = ((u_mm - self.u_lo_mm) / du - 0.5).clamp(0.0, (n - 1) as f64);
        let i = (x.floor() as usize).min(n - 1);
        if i + 1 >= n {
            return values[n - 1];
        }
        let f = x - i as f64;
        values[i] + f * (values[i + 1] - values[i])
    }

    /// kappa at coordinate u.
    pub fn kappa_at(&self, u_mm: f64) -> f64 {
        self.sample(&self.kappa_per_mm, u_mm)
    }

    /// (radial, hoop) mid-surface strain at coordinate u.
    pub fn strain_at(&self, u_mm: f64) -> [f64; 2] {
        [
            self.sample(&self.radial_strain, u_mm),
            self.sample(&self.hoop_strain, u_mm),
        ]
    }

    /// Whether any band shrinks or stretches the mid-surface.
    pub fn has_strain(&self) -> bool {
        let n = self.len.clamp(1, TABLE_BANDS);
        self.radial_strain[..n]
            .iter()
            .chain(&self.hoop_strain[..n])
            .any(|e| *e != 0.0)
    }
}

impl Kappa {
    /// kappa at coordinate u for a ribbon of mid-radius R.
    pub fn at(&self, mid_radius_mm: f64, u_mm: f64) -> f64 {
        match self {
            Kappa::Constant(k) => *k,
            Kappa::Latex(l) => l.kappa_per_mm(mid_radius_mm + u_mm),
            Kappa::Table(t) => t.kappa_at(u_mm),
        }
    }

    /// The measured table whose in-plane (radial, hoop) strain changes the reference metric
    /// from the flat ribbon's, if there is one.
    pub fn in_plane_strain(&self) -> Option<&RadialTable> {
        match self {
            Kappa::Table(t) if t.has_strain() => Some(t),
            _ => None,
        }
    }
}

/// The physical problem: the paper's curved ribbon (eq. abbb).
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// R: radius of the midline in the flat reference state.
    pub mid_radius_mm: f64,
    /// w: width, across the ribbon.
    pub width_mm: f64,
    /// An arc of opening theta0 or a closed ring.
    pub span: Span,
    /// t: thickness of the actuated shell.
    pub thickness_mm: f64,
    /// nu, in [0, 1/2].
    pub poisson: f64,
    /// kappa(u), the reference curvature across the width (eq. abbb).
    pub kappa: Kappa,
}

impl Problem {
    /// The best surface of revolution of this ribbon ([`crate::theory::revolution`]): the
    /// same energy with no mesh, exact for an arc whose ends do not matter. None for a closed
    /// ring, which cannot overcurve.
    pub fn toroidal_state(&self) -> Option<revolution::Revolution> {
        if self.span.is_closed() {
            return None;
        }
        let ribbon = revolution::Ribbon {
            mid_radius_mm: self.mid_radius_mm,
            width_mm: self.width_mm,
            thickness_mm: self.thickness_mm,
            poisson: self.poisson,
        };
        let r = self.mid_radius_mm;
        Some(revolution::toroidal_state(&ribbon, &|u| {
            self.kappa.at(r, u)
        }))
    }

    /// Every value in range, naming the spec key of the first one that is not.
    pub(crate) fn check(&self) -> Result<()> {
        let bad = |k: &str, v: f64, a: &str| Err(Error::invalid(k, v, a));
        if !(self.width_mm.is_finite() && self.width_mm > 0.0) {
            return bad("ribbon.width_mm", self.width_mm, "expected w > 0");
        }
        if !(self.mid_radius_mm.is_finite() && self.mid_radius_mm > 0.5 * self.width_mm) {
            return bad(
                "ribbon.mid_radius_mm",
                self.mid_radius_mm,
                &format!("expected R > w/2 = {}", 0.5 * self.width_mm),
            );
        }
        if !(self.thickness_mm.is_finite() && self.thickness_mm > 0.0) {
            return bad("ribbon.thickness_mm", self.thickness_mm, "expected t > 0");
        }
        if !(0.0..=0.5).contains(&self.poisson) {
            return bad("ribbon.poisson", self.poisson, "expected nu in [0, 0.5]");
        }
        if let Span::Arc { opening_rad } = self.span {
            if !(opening_rad > 0.0 && opening_rad < std::f64::consts::TAU) {
                return bad(
                    "ribbon.opening_deg",
                    opening_rad.to_degrees(),
                    "expected (0, 360)",
                );
            }
        }
        for u in [-0.5 * self.width_mm, 0.0, 0.5 * self.width_mm] {
            let k = self.kappa.at(self.mid_radius_mm, u);
            if !k.is_finite() {
                return bad("ribbon.kappa_per_mm", k, "expected a finite curvature");
            }
        }
        Ok(())
    }
}
