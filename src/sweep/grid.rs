//! The sweep file: a base ribbon and a grid over kappa w and R t kappa^2 (or width).
//!
//! ```toml
//! name = "phase"
//! [base]
//! mid_radius_mm = 60.0
//! width_mm = 10.0
//! opening_deg = 180.0      # or closed = true
//! poisson = 0.5
//! [solver]
//! target_triangles = 1200
//! [grid]
//! kappa_w = { from = 0.3, to = 6.0, count = 6, log = true }   # or a list [0.5, 1.0]
//! rtk2 = { from = 1e-3, to = 1.0, count = 7, log = true }
//! ```
//! A top-level `warm_start = true` starts each point beyond the intermediate band from its
//! solved neighbour along the X axis.
//! Each point sets kappa = kappa_w / w and t = rtk2 / (R kappa^2).

use crate::error::{Error, Result};
use crate::spec::raw::{RibbonToml, SolverToml, SpecFile};
use crate::spec::{Route, SolverSettings, Span};
use serde::Deserialize;

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct SweepToml {
    name: Option<String>,
    warm_start: Option<bool>,
    base: BaseToml,
    solver: Option<SolverToml>,
    grid: GridToml,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct BaseToml {
    mid_radius_mm: f64,
    width_mm: f64,
    opening_deg: Option<f64>,
    closed: Option<bool>,
    poisson: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct GridToml {
    kappa_w: Axis,
    rtk2: Axis,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
enum Axis {
    List(Vec<f64>),
    Range {
        from: f64,
        to: f64,
        count: usize,
        #[serde(default)]
        log: bool,
    },
}

impl Axis {
    fn values(&self, key: &str) -> Result<Vec<f64>> {
        let v = match self {
            Axis::List(v) => v.clone(),
            Axis::Range {
                from,
                to,
                count,
                log,
            } => {
                if *count == 0 || *count > 10_000 {
                    return Err(Error::invalid(
                        &format!("{key}.count"),
                        count,
                        "expected 1..=10000",
                    ));
                }
                if *log && (*from <= 0.0 || *to <= 0.0) {
                    return Err(Error::invalid(
                        &format!("{key}.from"),
                        from,
                        "a log range needs from > 0 and to > 0",
                    ));
                }
                (0..*count)
                    .map(|i| {
                        let s = if *count == 1 {
                            0.0
                        } else {
                            i as f64 / (*count - 1) as f64
                        };
                        if *log {
                            from * (to / from).powf(s)
                        } else {
                            from + (to - from) * s
                        }
                    })
                    .collect()
            }
        };
        if v.is_empty() || v.iter().any(|x| !x.is_finite() || *x <= 0.0) {
            return Err(Error::invalid(
                key,
                format!("{v:?}"),
                "expected positive finite values",
            ));
        }
        Ok(v)
    }
}

/// Grid points thicker than this fraction of the width are not thin shells: skipped.
pub(crate) const MAX_THICKNESS_RATIO: f64 = 0.2;
/// Grid points thinner than this fraction of the width are skipped (t/w of the paper's
/// thinnest samples is ~1e-3).
pub(crate) const MIN_THICKNESS_RATIO: f64 = 1e-4;

/// One grid point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepPoint {
    /// Index in the full (unsharded) grid: row-major over (kappa_w, rtk2).
    pub index: usize,
    /// kappa w, the grid's first axis.
    pub kappa_w: f64,
    /// X = R t kappa^2, the grid's second axis.
    pub rtk2: f64,
    /// R, from `[base]`.
    pub mid_radius_mm: f64,
    /// w, from `[base]`.
    pub width_mm: f64,
    /// t = X / (R kappa^2).
    pub thickness_mm: f64,
    /// kappa = kappa_w / w.
    pub kappa_per_mm: f64,
    /// nu, from `[base]`.
    pub poisson: f64,
    /// The arc or ring of `[base]`.
    pub span: Span,
}

/// A grid point the sweep does not solve, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct SkippedPoint {
    /// Index in the full grid.
    pub index: usize,
    /// kappa w of the point.
    pub kappa_w: f64,
    /// X = R t kappa^2 of the point.
    pub rtk2: f64,
    /// The thickness it would have.
    pub thickness_mm: f64,
    /// Why it is left out, in words.
    pub reason: String,
}

/// A validated sweep.
#[derive(Debug, Clone)]
pub struct Sweep {
    /// Names the CSV (`NAME.csv`, `NAME.shard-K-of-N.csv`).
    pub name: String,
    /// The thin-shell grid points, in index order.
    pub points: Vec<SweepPoint>,
    /// The grid points outside thin-shell theory or below what a mesh resolves, in index
    /// order: not solved, and said so.
    pub skipped: Vec<SkippedPoint>,
    /// The `[solver]` table, checked as a spec's.
    pub solver: SolverSettings,
    /// `warm_start = true`: a point beyond the intermediate band starts from the toroidal
    /// shape of the point before it along its kappa w row ([`super::solve_point_from`]).
    pub warm_start: bool,
}

impl Sweep {
    /// Parse and validate sweep TOML.
    pub fn parse(text: &str, origin: &str) -> Result<Sweep> {
        let raw: SweepToml = toml::from_str(text).map_err(|e| Error::Parse {
            path: origin.into(),
            message: e.message().to_string(),
        })?;
        let b = &raw.base;
        let span = b.span()?;
        let solver = match &raw.solver {
            Some(s) => b.solver(s, origin)?,
            None => SolverSettings::default(),
        };
        let kws = raw.grid.kappa_w.values("grid.kappa_w")?;
        let xs = raw.grid.rtk2.values("grid.rtk2")?;
        if let Some(n) = &raw.name {
            crate::io::check_name("name", n)?;
        }
        let (points, skipped) = b.points(span, &kws, &xs);
        Ok(Sweep {
            name: raw.name.unwrap_or_else(|| "sweep".into()),
            points,
            skipped,
            solver,
            warm_start: raw.warm_start.unwrap_or(false),
        })
    }
}

impl BaseToml {
    /// The ribbon's span, after the base values are checked.
    fn span(&self) -> Result<Span> {
        if !(self.mid_radius_mm.is_finite() && self.mid_radius_mm > 0.0) {
            return Err(Error::invalid(
                "base.mid_radius_mm",
                self.mid_radius_mm,
                "expected > 0 mm",
            ));
        }
        let two_r = 2.0 * self.mid_radius_mm;
        if !(self.width_mm.is_finite() && self.width_mm > 0.0 && self.width_mm < two_r) {
            return Err(Error::invalid(
                "base.width_mm",
                self.width_mm,
                format!("expected 0 < w < 2R = {two_r} mm"),
            ));
        }
        if !(0.0..=0.5).contains(&self.poisson) {
            return Err(Error::invalid(
                "base.poisson",
                self.poisson,
                "expected [0, 0.5]",
            ));
        }
        match (self.closed, self.opening_deg) {
            (Some(true), None) => Ok(Span::Closed),
            (Some(true), Some(_)) => Err(Error::Conflict {
                first: "base.closed".into(),
                second: "base.opening_deg".into(),
                why: "a ring has no opening".into(),
            }),
            (_, Some(d)) if d > 0.0 && d < 360.0 => Ok(Span::Arc {
                opening_rad: d.to_radians(),
            }),
            (_, Some(d)) => Err(Error::invalid(
                "base.opening_deg",
                d,
                "expected (0, 360) deg",
            )),
            (_, None) => Err(Error::Missing {
                key: "base.opening_deg".into(),
                hint: "or closed = true".into(),
            }),
        }
    }

    /// The `[solver]` table, checked as a spec's is (through a stand-in spec of the base
    /// ribbon). A sweep solves the target ribbon, so no other route is accepted.
    fn solver(&self, s: &SolverToml, origin: &str) -> Result<SolverSettings> {
        let f = SpecFile {
            ribbon: Some(RibbonToml {
                mid_radius_mm: Some(self.mid_radius_mm),
                width_mm: Some(self.width_mm),
                opening_deg: Some(90.0),
                kappa_w: Some(1.0),
                ..Default::default()
            }),
            solver: Some(s.clone()),
            ..Default::default()
        };
        let solver = crate::spec::validate(&f, origin)?.0.solver;
        if let Some(route) = solver.route.filter(|r| *r != Route::Target) {
            return Err(Error::invalid(
                "solver.route",
                format!("{route:?}").to_lowercase(),
                "a sweep has no [print] or [cut] table; omit it or give \"target\"",
            ));
        }
        Ok(solver)
    }

    /// The grid points, row-major over (kappa w, X): kappa = kappa_w / w and
    /// t = X / (R kappa^2); and those skipped.
    fn points(&self, span: Span, kws: &[f64], xs: &[f64]) -> (Vec<SweepPoint>, Vec<SkippedPoint>) {
        let mut points = Vec::new();
        let mut skipped = Vec::new();
        let mut index = 0;
        for &kw in kws {
            for &x in xs {
                let kappa = kw / self.width_mm;
                let t = x / (self.mid_radius_mm * kappa * kappa);
                // Outside thin-shell theory (t/w > 0.2) or below what a mesh resolves: the
                // index still advances so that shards and merges stay aligned.
                let ratio = t / self.width_mm;
                if let Some(reason) = skip_reason(ratio) {
                    skipped.push(SkippedPoint {
                        index,
                        kappa_w: kw,
                        rtk2: x,
                        thickness_mm: t,
                        reason,
                    });
                } else {
                    points.push(SweepPoint {
                        index,
                        kappa_w: kw,
                        rtk2: x,
                        mid_radius_mm: self.mid_radius_mm,
                        width_mm: self.width_mm,
                        thickness_mm: t,
                        kappa_per_mm: kappa,
                        poisson: self.poisson,
                        span,
                    });
                }
                index += 1;
            }
        }
        (points, skipped)
    }
}

/// Why a point of thickness ratio t/w is not solved, if it is not.
fn skip_reason(ratio: f64) -> Option<String> {
    if ratio > MAX_THICKNESS_RATIO {
        Some(format!(
            "t/w = {ratio:.3} > {MAX_THICKNESS_RATIO}: too thick for thin-shell theory"
        ))
    } else if ratio < MIN_THICKNESS_RATIO {
        Some(format!(
            "t/w = {ratio:.1e} < {MIN_THICKNESS_RATIO:.0e}: thinner than a mesh resolves"
        ))
    } else {
        None
    }
}

/// `--shard K/N`: every N-th point starting at K (0-based).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// This shard's number, 0-based.
    pub k: usize,
    /// How many shards.
    pub n: usize,
}

impl std::str::FromStr for Shard {
    type Err = Error;
    fn from_str(s: &str) -> Result<Shard> {
        let bad = || Error::invalid("--shard", s, "expected K/N with 0 <= K < N, e.g. 0/4");
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let k: usize = k.trim().parse().map_err(|_| bad())?;
        let n: usize = n.trim().parse().map_err(|_| bad())?;
        if n == 0 || k >= n {
            return Err(bad());
        }
        Ok(Shard { k, n })
    }
}

impl Shard {
    /// Whether the point of grid index `index` belongs to this shard.
    pub fn contains(&self, index: usize) -> bool {
        index % self.n == self.k
    }
}
