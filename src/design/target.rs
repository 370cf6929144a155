//! The design target: what shape the user wants, by which route, within which limits. Parsed
//! from TOML and validated; every error names the field.

use crate::error::{Error, Result};
use serde::Deserialize;
use std::path::Path;

/// The raw TOML of a target file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTarget {
    name: Option<String>,
    target: RawShape,
    make: Option<RawMake>,
    print: Option<toml::Table>,
    cut: Option<toml::Table>,
    limits: Option<RawLimits>,
    solver: Option<RawSolver>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawShape {
    shape: String,
    sides: Option<i64>,
    circumradius_mm: Option<f64>,
    side_mm: Option<f64>,
    midline_radius_mm: Option<f64>,
    tube_radius_mm: Option<f64>,
    arc_deg: Option<f64>,
    closed: Option<bool>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMake {
    route: Option<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLimits {
    max_width_mm: Option<f64>,
    thickness_mm: Option<[f64; 2]>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSolver {
    target_triangles: Option<usize>,
}

/// The actuated shape wanted.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[serde(tag = "shape", rename_all = "lowercase")]
pub enum Shape {
    /// A torus segment (the toroidal regime, eq. lambda).
    Torus {
        /// Radius of the actuated midline.
        midline_radius_mm: f64,
        /// Radius of the cross-section, 1 / kappa.
        tube_radius_mm: f64,
        /// The angle the actuated midline subtends; `None` for a closed ring.
        arc_deg: Option<f64>,
    },
    /// A closed ring folded into a regular polygon of tubular facets (eq. theta).
    Polygon {
        /// Number of sides (facets).
        sides: u32,
        /// Centre to corner after actuation.
        circumradius_mm: f64,
    },
}

/// The fabrication route.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Make {
    /// The PLA bilayer print.
    Print,
    /// The stretched-latex cut.
    Cut,
}

/// What the user can make.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct Limits {
    /// The widest ribbon allowed.
    pub max_width_mm: Option<f64>,
    /// The thickness range allowed.
    pub thickness_mm: Option<[f64; 2]>,
}

/// A validated target.
#[derive(Debug, Clone, PartialEq)]
pub struct Target {
    /// Names the spec and the output files.
    pub name: String,
    /// The shape wanted.
    pub shape: Shape,
    /// The route.
    pub make: Make,
    /// `[print]` keys passed on into the spec (the design sets the layers).
    pub print: toml::Table,
    /// `[cut]` keys passed on into the spec.
    pub cut: toml::Table,
    /// The limits.
    pub limits: Limits,
    /// The mesh of the forward solves (and of the written spec's `[solver]`).
    pub target_triangles: Option<usize>,
}

fn positive(key: &str, v: Option<f64>, what: &str) -> Result<f64> {
    let v = v.ok_or_else(|| Error::Missing {
        key: key.into(),
        hint: what.into(),
    })?;
    if !(v.is_finite() && v > 0.0) {
        return Err(Error::invalid(key, v, "a positive number of mm"));
    }
    Ok(v)
}

fn shape(s: &RawShape) -> Result<Shape> {
    match s.shape.as_str() {
        "polygon" => polygon(s),
        "torus" => torus(s),
        other => Err(Error::invalid(
            "target.shape",
            format!("{other:?}"),
            "\"polygon\" or \"torus\"",
        )),
    }
}

fn polygon(s: &RawShape) -> Result<Shape> {
    let sides = s.sides.ok_or_else(|| Error::Missing {
        key: "target.sides".into(),
        hint: "a polygon target needs its number of sides, e.g. sides = 6".into(),
    })?;
    if sides < 3 {
        return Err(Error::Infeasible {
            limit: "target.sides".into(),
            why: format!("a closed ring folds into at least 3 facets, not {sides}"),
            nearest: "sides = 3".into(),
        });
    }
    if sides > 64 {
        return Err(Error::invalid("target.sides", sides, "at most 64"));
    }
    let n = sides as u32;
    let circumradius_mm = match (s.circumradius_mm, s.side_mm) {
        (Some(_), Some(_)) => {
            return Err(Error::Conflict {
                first: "target.circumradius_mm".into(),
                second: "target.side_mm".into(),
                why: "give one of them".into(),
            })
        }
        (None, Some(side)) => {
            let side = positive("target.side_mm", Some(side), "")?;
            side / (2.0 * (std::f64::consts::PI / n as f64).sin())
        }
        (c, None) => positive(
            "target.circumradius_mm",
            c,
            "a polygon target needs circumradius_mm (centre to corner) or side_mm",
        )?,
    };
    for (key, v) in [
        ("target.midline_radius_mm", s.midline_radius_mm),
        ("target.tube_radius_mm", s.tube_radius_mm),
        ("target.arc_deg", s.arc_deg),
    ] {
        if let Some(v) = v {
            return Err(Error::invalid(key, v, "only for shape = \"torus\""));
        }
    }
    Ok(Shape::Polygon {
        sides: n,
        circumradius_mm,
    })
}

fn torus(s: &RawShape) -> Result<Shape> {
    let midline_radius_mm = positive(
        "target.midline_radius_mm",
        s.midline_radius_mm,
        "a torus target needs the actuated midline's radius",
    )?;
    let tube_radius_mm = positive(
        "target.tube_radius_mm",
        s.tube_radius_mm,
        "a torus target needs the cross-section's radius (1 / kappa)",
    )?;
    let arc_deg = match (s.arc_deg, s.closed.unwrap_or(false)) {
        (Some(_), true) => {
            return Err(Error::Conflict {
                first: "target.arc_deg".into(),
                second: "target.closed".into(),
                why: "an open arc or a closed ring, not both".into(),
            })
        }
        (None, true) => None,
        (Some(a), false) if a.is_finite() && a > 0.0 && a < 720.0 => Some(a),
        (Some(a), false) => {
            return Err(Error::invalid(
                "target.arc_deg",
                a,
                "between 0 and 720 degrees (or closed = true)",
            ))
        }
        (None, false) => {
            return Err(Error::Missing {
                key: "target.arc_deg".into(),
                hint: "give the angle the actuated arc subtends, or closed = true".into(),
            })
        }
    };
    if let Some(n) = s.sides {
        return Err(Error::invalid(
            "target.sides",
            n,
            "only for shape = \"polygon\"",
        ));
    }
    Ok(Shape::Torus {
        midline_radius_mm,
        tube_radius_mm,
        arc_deg,
    })
}

fn limits(l: Option<&RawLimits>) -> Result<Limits> {
    let Some(l) = l else {
        return Ok(Limits::default());
    };
    if let Some(w) = l.max_width_mm {
        positive("limits.max_width_mm", Some(w), "")?;
    }
    if let Some([lo, hi]) = l.thickness_mm {
        if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo <= hi) {
            return Err(Error::invalid(
                "limits.thickness_mm",
                format!("[{lo}, {hi}]"),
                "[min, max] with 0 < min <= max (mm)",
            ));
        }
    }
    Ok(Limits {
        max_width_mm: l.max_width_mm,
        thickness_mm: l.thickness_mm,
    })
}

impl Target {
    /// Parse and validate target TOML; `origin` names it in messages. Without `name` the
    /// target is called `design`.
    pub fn parse(text: &str, origin: &str) -> Result<Target> {
        Self::parse_named(text, origin, "design")
    }

    fn parse_named(text: &str, origin: &str, fallback: &str) -> Result<Target> {
        let raw: RawTarget = toml::from_str(text).map_err(|e| Error::Parse {
            path: origin.into(),
            message: e.message().trim().to_string(),
        })?;
        let name = raw.name.clone().unwrap_or_else(|| fallback.into());
        crate::io::check_name("name", &name)?;
        let make = match raw.make.as_ref().and_then(|m| m.route.as_deref()) {
            None | Some("print") => Make::Print,
            Some("cut") => Make::Cut,
            Some(other) => {
                return Err(Error::invalid(
                    "make.route",
                    format!("{other:?}"),
                    "\"print\" or \"cut\"",
                ))
            }
        };
        if let Some(n) = raw.solver.as_ref().and_then(|s| s.target_triangles) {
            if !(200..=200_000).contains(&n) {
                return Err(Error::invalid(
                    "solver.target_triangles",
                    n,
                    "200 to 200000",
                ));
            }
        }
        Ok(Target {
            name,
            shape: shape(&raw.target)?,
            make,
            print: raw.print.unwrap_or_default(),
            cut: raw.cut.unwrap_or_default(),
            limits: limits(raw.limits.as_ref())?,
            target_triangles: raw.solver.and_then(|s| s.target_triangles),
        })
    }

    /// Read and validate a target file; a file without `name` is named after its stem.
    pub fn load(path: &Path) -> Result<Target> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        let stem = crate::io::name_from_stem(path, "design");
        Target::parse_named(&text, &path.display().to_string(), &stem)
    }
}
