//! Inverse design: from the shape a user wants (a torus segment, a faceted polygon) to a spec
//! whose forward prediction has it. [`target`] reads the wish, [`guess`] inverts the paper's
//! closed forms for a first ribbon, [`feasible`] holds the route's and the user's limits, and
//! [`correct`] (tori) and [`polygon`] run forward solves (the same `predict` a user runs on
//! the written spec) and correct the ribbon on the solver's own measurements until they
//! meet the target.
//!
//! Design sits beside scenes and sweeps: it uses spec, print, cut and predict; nothing below
//! it imports it.
#![warn(missing_docs)]

pub mod correct;
pub mod feasible;
pub mod guess;
pub mod polygon;
pub mod target;

use crate::error::{Error, Result};
use crate::predict::{self, Prediction};
use crate::profile::ProfileSet;
use crate::spec::Spec;
use feasible::{PrintRoute, Stack};
use guess::Params;
use serde_json::{Map, Value};
use target::{Make, Shape, Target};

/// The default mesh of a torus's forward solves (written into the spec's `[solver]`): tori
/// are smooth. A polygon's spec names no mesh, so its forward solves and the user's
/// `predict` take the default one, whose rows across resolve the corners well enough to rank
/// states a few percent apart (a coarser mesh, whose corners cost more, can rank a count
/// that lies between two others above both).
const TORUS_TRIANGLES: usize = 2000;

/// The polygon seeds a polygon design's spec lets `predict` add past the edge of its
/// nucleation range (`solver.extra_seeds`): the n-gon must be the lowest state found with
/// the counts on both sides of it tried (a closed ring's range is eq. theta's count and one
/// more; the edge rule adds one fewer when the fewest-sided seed's state is lowest, and more
/// sides while the most-sided one's is).
const POLYGON_EXTRA_SEEDS: usize = 3;

/// The route with what its limits need.
#[derive(Debug, Clone)]
pub enum Fab {
    /// The PLA print.
    Print(PrintRoute),
    /// The latex cut, with its bilayer thickness.
    Cut {
        /// Active plus passive sheet.
        thickness_mm: f64,
    },
}

/// A finished design.
#[derive(Debug, Clone)]
pub struct Design {
    /// The target it was asked for.
    pub target: Target,
    /// The chosen ribbon.
    pub params: Params,
    /// The print stack (print route).
    pub stack: Option<Stack>,
    /// The written spec's text.
    pub spec_text: String,
    /// That spec, parsed.
    pub spec: Spec,
    /// The forward prediction of that spec.
    pub prediction: Prediction,
    /// Relative error per target quantity: (achieved - target) / target (sides: the
    /// difference in count).
    pub error: serde_json::Map<String, serde_json::Value>,
    /// Correction rounds (one forward solve each).
    pub iterations: usize,
    /// Forward predictions run.
    pub forward_solves: usize,
    /// What each polygon round's prediction found (sides, circumradius, and the ring it
    /// solved: R, w, kappa w, t), in order; empty for a torus.
    pub rounds: Vec<Value>,
    /// The cut's pre-stretch eps0 (cut route).
    pub pre_stretch: Option<f64>,
    /// Wall time of the design.
    pub wall_s: f64,
}

/// What a design's forward evaluations share.
pub struct Designer<'a> {
    /// The target.
    pub target: &'a Target,
    /// Where profiles are looked up.
    pub profiles: &'a ProfileSet,
    /// The route and its limits.
    pub fab: Fab,
    /// The forward solves' triangle count; None: `predict`'s default mesh.
    pub triangles: Option<usize>,
    /// Forward predictions run so far.
    pub solves: usize,
}

/// `v` to `decimals` places, as the spec file shows it (so the file reads as written).
fn round(v: f64, decimals: usize) -> f64 {
    format!("{v:.decimals$}").parse().unwrap_or(v)
}

fn cut_thickness(target: &Target, profiles: &ProfileSet) -> Result<f64> {
    let name = |k: &str| {
        target
            .cut
            .get(k)
            .and_then(|v| v.as_str())
            .unwrap_or("latex")
            .to_string()
    };
    let sheet = |k: &str, over: &str| -> Result<f64> {
        if let Some(t) = target.cut.get(over).and_then(|v| v.as_float()) {
            return Ok(t);
        }
        let m = profiles.material(&name(k))?;
        m.thickness_mm.ok_or_else(|| Error::Profile {
            kind: "material".into(),
            name: name(k),
            message: "`thickness_mm` is needed to design a cut with it".into(),
        })
    };
    Ok(sheet("active", "active_thickness_mm")? + sheet("passive", "passive_thickness_mm")?)
}

impl<'a> Designer<'a> {
    /// The designer of `target` (loads the route's profiles).
    pub fn new(target: &'a Target, profiles: &'a ProfileSet) -> Result<Designer<'a>> {
        let fab = match target.make {
            Make::Print => Fab::Print(PrintRoute::load(target, profiles)?),
            Make::Cut => Fab::Cut {
                thickness_mm: cut_thickness(target, profiles)?,
            },
        };
        let triangles = target.target_triangles.or(match target.shape {
            Shape::Torus { .. } => Some(TORUS_TRIANGLES),
            Shape::Polygon { .. } => None,
        });
        Ok(Designer {
            target,
            profiles,
            fab,
            triangles,
            solves: 0,
        })
    }

    /// The spec text of ribbon `p` made with `stack` (print) or by the cut.
    pub fn spec_text(&self, p: &Params, stack: Option<&Stack>) -> String {
        use toml::Value;
        let t = self.target;
        let mut ribbon = toml::Table::new();
        ribbon.insert(
            "mid_radius_mm".into(),
            Value::Float(round(p.mid_radius_mm, 3)),
        );
        ribbon.insert("width_mm".into(), Value::Float(round(p.width_mm, 3)));
        match p.opening_deg {
            Some(d) => ribbon.insert("opening_deg".into(), Value::Float(round(d, 3))),
            None => ribbon.insert("closed".into(), Value::Boolean(true)),
        };
        ribbon.insert(
            "kappa_per_mm".into(),
            Value::Float(round(p.kappa_per_mm, 6)),
        );
        let mut doc = toml::Table::new();
        doc.insert("name".into(), Value::String(t.name.clone()));
        doc.insert("ribbon".into(), Value::Table(ribbon));
        match (t.make, stack) {
            (Make::Print, Some(s)) => {
                let mut pr = t.print.clone();
                pr.entry("printer")
                    .or_insert(Value::String("prusa-mk3s".into()));
                pr.entry("material").or_insert(Value::String("pla".into()));
                pr.insert("passive_layer_mm".into(), Value::Float(s.passive_layer_mm));
                pr.insert("active_layer_mm".into(), Value::Float(s.active_layer_mm));
                pr.insert(
                    "active_layers".into(),
                    Value::Integer(s.active_layers.into()),
                );
                pr.insert(
                    "active_strain".into(),
                    Value::Float(round(s.active_strain, 6)),
                );
                doc.insert("print".into(), Value::Table(pr));
            }
            _ => {
                let mut cut = t.cut.clone();
                cut.entry("laser")
                    .or_insert(Value::String("generic".into()));
                cut.entry("active").or_insert(Value::String("latex".into()));
                cut.entry("passive")
                    .or_insert(Value::String("latex".into()));
                doc.insert("cut".into(), Value::Table(cut));
            }
        }
        let mut solver = toml::Table::new();
        if let Some(n) = self.triangles {
            solver.insert("target_triangles".into(), Value::Integer(n as i64));
        }
        if let Shape::Polygon { .. } = t.shape {
            solver.insert(
                "extra_seeds".into(),
                Value::Integer(POLYGON_EXTRA_SEEDS as i64),
            );
        }
        doc.insert("solver".into(), Value::Table(solver));
        let body = toml::to_string(&doc).unwrap_or_default();
        format!(
            "# Written by `ribbonfab design` for the target `{}`: a normal spec that print, cut\n# and predict accept as it is.\n{body}",
            t.name
        )
    }

    /// Parse `text` as the user's commands would, and check that its route can make it
    /// (the print's bed and layers, the cut's pre-stretch and sheet).
    pub fn spec(&self, text: &str) -> Result<Spec> {
        let (spec, _) = Spec::from_str_with_warnings(text, "the designed spec")?;
        match self.target.make {
            Make::Print => crate::print::plan(&spec, self.profiles).map(|_| ()),
            Make::Cut => crate::cut::plan(&spec, self.profiles).map(|_| ()),
        }?;
        Ok(spec)
    }

    /// One forward prediction of `text`: exactly what `ribbonfab predict` runs on it.
    pub fn forward(&mut self, text: &str) -> Result<(Spec, Prediction)> {
        let spec = self.spec(text)?;
        let (inputs, _) = predict::inputs(&spec, self.profiles)?;
        self.solves += 1;
        let p = predict::predict(&inputs, None)?;
        Ok((spec, p))
    }
}

/// Design `target`: closed-form guess, feasibility, forward corrections.
pub fn design(target: &Target, profiles: &ProfileSet) -> Result<Design> {
    let start = std::time::Instant::now();
    let mut d = Designer::new(target, profiles)?;
    let mut out = match target.shape {
        Shape::Torus { .. } => correct::torus(&mut d)?,
        Shape::Polygon { .. } => polygon::polygon(&mut d)?,
    };
    if target.make == Make::Cut {
        out.pre_stretch = Some(crate::cut::plan(&out.spec, profiles)?.eps0());
    }
    out.wall_s = start.elapsed().as_secs_f64();
    Ok(out)
}

impl Design {
    /// The design as `design --json` prints it: `target`, `spec` (the chosen ribbon and how
    /// it is made), `predicted` (the forward prediction's measurements), `error` (relative,
    /// per target quantity), `forward_solves`, `wall_s`.
    pub fn json(&self) -> Value {
        let r = &self.prediction.record;
        let p = &self.params;
        let mut spec = Map::new();
        spec.insert(
            "mid_radius_mm".into(),
            self.spec.ribbon.mid_radius_mm.into(),
        );
        spec.insert("width_mm".into(), self.spec.ribbon.width_mm.into());
        spec.insert("thickness_mm".into(), r.thickness_mm.into());
        spec.insert("kappa_per_mm".into(), r.kappa.used_per_mm[1].into());
        spec.insert(
            "kappa_w".into(),
            (r.kappa.used_per_mm[1] * p.width_mm).into(),
        );
        match self.spec.ribbon.span {
            crate::spec::Span::Arc { opening_rad } => {
                spec.insert("opening_deg".into(), opening_rad.to_degrees().into())
            }
            crate::spec::Span::Closed => spec.insert("closed".into(), true.into()),
        };
        spec.insert("route".into(), feasible::route_key(self.target.make).into());
        if let Some(s) = &self.stack {
            spec.insert(
                "layers".into(),
                serde_json::to_value(s).unwrap_or(Value::Null),
            );
        }
        if let Some(e) = self.pre_stretch {
            spec.insert("pre_stretch".into(), e.into());
        }
        let sh = &r.shape;
        let mut predicted = Map::new();
        predicted.insert("regime".into(), r.regime.to_string().into());
        predicted.insert("facets".into(), r.facets.into());
        predicted.insert("overcurvature".into(), r.overcurvature.into());
        let opt = |m: &mut Map<String, Value>, k: &str, v: Option<f64>| {
            if let Some(v) = v {
                m.insert(k.into(), v.into());
            }
        };
        opt(&mut predicted, "midline_radius_mm", sh.midline_radius_mm);
        opt(&mut predicted, "arc_deg", sh.arc_deg);
        opt(&mut predicted, "tube_radius_mm", sh.tube_radius_mm);
        opt(&mut predicted, "circumradius_mm", sh.circumradius_mm);
        let mut target = Map::new();
        target.insert("name".into(), self.target.name.clone().into());
        target.insert("route".into(), feasible::route_key(self.target.make).into());
        if let Value::Object(m) = serde_json::to_value(self.target.shape).unwrap_or(Value::Null) {
            target.extend(m);
        }
        let mut doc = Map::new();
        doc.insert("target".into(), target.into());
        doc.insert("spec".into(), spec.into());
        doc.insert("predicted".into(), predicted.into());
        doc.insert("error".into(), self.error.clone().into());
        doc.insert("forward_solves".into(), self.forward_solves.into());
        doc.insert("iterations".into(), self.iterations.into());
        if !self.rounds.is_empty() {
            doc.insert("rounds".into(), self.rounds.clone().into());
        }
        doc.insert("wall_s".into(), self.wall_s.into());
        doc.into()
    }

    /// Target against achieved, one line per quantity: `quantity | target | achieved | error`.
    pub fn rows(&self) -> Vec<[String; 4]> {
        let sh = &self.prediction.record.shape;
        let row = |q: &str, t: f64, a: Option<f64>| {
            [
                q.to_string(),
                format!("{t:.3}"),
                a.map_or("-".into(), |a| format!("{a:.3}")),
                a.map_or("-".into(), |a| format!("{:+.2}%", 100.0 * (a - t) / t)),
            ]
        };
        match self.target.shape {
            Shape::Torus {
                midline_radius_mm,
                tube_radius_mm,
                arc_deg,
            } => {
                let mut v = vec![row(
                    "midline radius (mm)",
                    midline_radius_mm,
                    sh.midline_radius_mm,
                )];
                if let Some(a) = arc_deg {
                    v.push(row("arc (deg)", a, sh.arc_deg));
                }
                v.push(row("tube radius (mm)", tube_radius_mm, sh.tube_radius_mm));
                v
            }
            Shape::Polygon {
                sides,
                circumradius_mm,
            } => vec![
                [
                    "sides".into(),
                    sides.to_string(),
                    self.prediction
                        .record
                        .facets
                        .map_or("-".into(), |f| f.to_string()),
                    String::new(),
                ],
                row("circumradius (mm)", circumradius_mm, sh.circumradius_mm),
            ],
        }
    }

    /// The report: the chosen ribbon and a Markdown table of target against achieved.
    pub fn report_md(&self) -> String {
        let r = &self.prediction.record;
        let mut s = format!(
            "# Design `{}`\n\nR = {:.3} mm, w = {:.3} mm, t = {:.3} mm, kappa = {:.5} /mm ({} route); predicted regime {}, after {} forward solve{} in {:.1} s.\n\n| quantity | target | achieved | error |\n| --- | --- | --- | --- |\n",
            self.target.name,
            self.spec.ribbon.mid_radius_mm,
            self.spec.ribbon.width_mm,
            r.thickness_mm,
            r.kappa.used_per_mm[1],
            feasible::route_key(self.target.make),
            r.regime,
            self.forward_solves,
            if self.forward_solves == 1 { "" } else { "s" },
            self.wall_s
        );
        for [a, b, c, d] in self.rows() {
            s.push_str(&format!("| {a} | {b} | {c} | {d} |\n"));
        }
        s
    }
}
