//! The physical problem the shell solves: the paper's curved ribbon (eq. abbb), a strip of
//! mid-radius R and width w over an arc or a closed ring, of thickness t and Poisson ratio
//! nu, with a reference curvature kappa across the width.

use super::field::ReferenceField;
use crate::error::{Error, Result};
use crate::theory::latex::LatexCurvature;
use crate::theory::revolution;
use std::sync::Arc;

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
#[derive(Debug, Clone, PartialEq)]
pub enum Kappa {
    /// Constant kappa (PLA, or the target of a spec).
    Constant(f64),
    /// kappa(r = R + u) of a stretched-latex bilayer.
    Latex(LatexCurvature),
    /// kappa, the line direction and the mid-surface's in-plane strain measured cell by
    /// cell in (u, theta) (the as-built reference fields of a toolpath); shared, since a
    /// problem is cloned a few times per solve.
    Field(Arc<ReferenceField>),
}

impl Kappa {
    /// kappa at coordinate u for a ribbon of mid-radius R (a measured field's mean along
    /// the ribbon).
    pub fn at(&self, mid_radius_mm: f64, u_mm: f64) -> f64 {
        match self {
            Kappa::Constant(k) => *k,
            Kappa::Latex(l) => l.kappa_per_mm(mid_radius_mm + u_mm),
            Kappa::Field(f) => f.kappa_at(u_mm),
        }
    }

    /// The measured field, if there is one.
    pub fn field(&self) -> Option<&ReferenceField> {
        match self {
            Kappa::Field(f) => Some(f),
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
