//! The prediction cache: a content hash of everything a solve depends on (geometry,
//! thickness, Poisson ratio, the reference curvature actually used, solver settings and the
//! code's cache version), and JSON predictions stored under `DIR/.cache/`.

use super::record::Prediction;
use super::resolve::Inputs;
use crate::error::{Error, Result};
use crate::shell::Kappa;
use crate::spec::Span;
use std::path::{Path, PathBuf};

/// Bump when the solver's output for the same inputs changes, or the stored format does.
/// 2: the round-off floor counts as convergence, overcurved seeds for arcs.
/// 3: centred starts, step expansion, the one-law transition model (nucleation candidates,
///    analytic regime and thickness thresholds).
/// 4: analytic.lambda_revolution, the finite-thickness toroidal state.
/// 5: toroidal-regime arcs start from the torus.
/// 6: the mesh is stored as the solver's own type, stop reasons and starts typed.
/// 7: every distinct converged state (`states`).
/// 8: the estimated and measured memory (`memory`).
/// 12: as-built fields per (u, theta) cell, with the line direction and shear.
/// 13: close faceted states ranked on finer meshes (`solver.rank_refinement`).
/// 14: states of another count within one count's spread (`states[].within_count_spread`).
/// 15: rows across the default mesh of a ribbon that can facet (`SolveOptions::min_across`).
/// 16: a closed ring with one or two corners is intermediate, not faceted.
/// 17: a closed ring's flat start bends its true-Hessian steps too, with or without seeds.
/// 18: a closed ring's polygon seeds bend their true-Hessian steps.
/// 19: an arc's flat and overcurved starts beside polygon seeds bend their steps.
pub(crate) const CACHE_VERSION: u32 = 19;

/// A 128-bit FNV-1a hash (two 64-bit lanes with different offsets), hex encoded. Not
/// cryptographic: it only has to tell inputs apart.
#[derive(Debug, Clone)]
pub(crate) struct Hasher {
    a: u64,
    b: u64,
}

impl Default for Hasher {
    fn default() -> Self {
        Hasher {
            a: 0xcbf2_9ce4_8422_2325,
            b: 0x6c62_272e_07bb_0142,
        }
    }
}

impl Hasher {
    fn bytes(&mut self, data: &[u8]) -> &mut Self {
        for &x in data {
            self.a = (self.a ^ x as u64).wrapping_mul(0x0000_0100_0000_01b3);
            self.b = (self.b ^ x as u64).wrapping_mul(0x0000_0100_0000_01b3 ^ 0x5bd1_e995);
        }
        self
    }
    /// A labelled value, so that fields cannot shift into each other.
    pub(crate) fn field(&mut self, name: &str, value: &str) -> &mut Self {
        self.bytes(name.as_bytes())
            .bytes(b"=")
            .bytes(value.as_bytes())
            .bytes(b";")
    }
    /// An f64 by its bits (exact).
    pub(crate) fn f64(&mut self, name: &str, v: f64) -> &mut Self {
        self.field(name, &format!("{:016x}", v.to_bits()))
    }
    /// The digest so far, as 32 hex digits.
    pub(crate) fn hex(&self) -> String {
        format!("{:016x}{:016x}", self.a, self.b)
    }
}

/// Content hash of everything the solve depends on (and nothing else: print speeds,
/// temperatures or laser colours do not change it).
pub(crate) fn cache_key(i: &Inputs) -> String {
    let mut h = Hasher::default();
    h.field("version", &CACHE_VERSION.to_string());
    let p = &i.problem;
    h.f64("R", p.mid_radius_mm)
        .f64("w", p.width_mm)
        .f64("t", p.thickness_mm)
        .f64("nu", p.poisson);
    match p.span {
        Span::Arc { opening_rad } => h.f64("theta0", opening_rad),
        Span::Closed => h.field("span", "closed"),
    };
    match &p.kappa {
        Kappa::Constant(k) => h.f64("kappa", *k),
        Kappa::Latex(l) => h
            .f64("rmin", l.profile.r_min_mm)
            .f64("rmax", l.profile.r_max_mm)
            .f64("eps0", l.profile.eps0)
            .f64("gain", l.gain_per_mm),
        Kappa::Field(f) => {
            h.f64("u_lo", f.u_mm[0])
                .f64("u_hi", f.u_mm[1])
                .f64("t_lo", f.theta_rad[0])
                .f64("t_hi", f.theta_rad[1])
                .field("closed", &f.closed.to_string())
                .field("n_u", &f.n_u.to_string());
            for c in &f.cells {
                h.f64("k", c.kappa_per_mm)
                    .f64("line", c.line_rad)
                    .f64("er", c.radial_strain)
                    .f64("eh", c.hoop_strain)
                    .f64("erh", c.shear_strain);
            }
            &mut h
        }
    };
    let o = &i.options;
    h.field("tri", &o.target_triangles.to_string())
        .f64("h", o.mesh_size_mm.unwrap_or(-1.0))
        .f64("tol", o.tolerance)
        .field("maxit", &o.max_iterations.to_string())
        .field("convexify", &format!("{:?}", o.convexify))
        .f64("exact_below", o.exact_below)
        .field("saddle_escapes", &o.max_saddle_escapes.to_string())
        .field("geodesic", &o.geodesic.to_string())
        .field("geodesic_exact", &o.geodesic_exact.to_string())
        .field("grading", &format!("{:?}", o.grading));
    h.field("candidates", &format!("{:?}", i.candidates))
        .field("fallback", &format!("{:?}", i.fallback))
        .field("extra_seeds", &i.extra_seeds.to_string())
        .field("rank_refinement", &format!("{:?}", i.rank_refinement))
        .f64("rank_within", i.rank_within);
    h.hex()
}

/// Where a prediction with this key lives.
fn path_for(dir: &Path, key: &str) -> PathBuf {
    dir.join(".cache").join(format!("{key}.json"))
}

/// A cached prediction, if present and readable under this code's format (an unreadable or
/// older file is simply solved again and overwritten).
pub(crate) fn load(dir: &Path, key: &str) -> Option<Prediction> {
    parse(&std::fs::read_to_string(path_for(dir, key)).ok()?)
}

/// A cache file's text as a prediction, or None when it is not one this code wrote: not
/// JSON of this format, or a mesh whose arrays disagree (a corrupted or hand-edited file
/// must be solved again, never drawn from).
pub fn parse(text: &str) -> Option<Prediction> {
    serde_json::from_str::<Prediction>(text)
        .ok()
        .filter(|p| p.mesh.is_consistent())
}

/// Store a prediction atomically.
pub(crate) fn store(dir: &Path, key: &str, prediction: &Prediction) -> Result<()> {
    let json = serde_json::to_string(prediction).map_err(|source| Error::Json {
        what: "the cached prediction".into(),
        source,
    })?;
    let p = path_for(dir, key);
    let d = p.parent().unwrap_or(dir);
    std::fs::create_dir_all(d).map_err(|e| Error::io(d, e))?;
    crate::io::write_atomic(&p, json.as_bytes())
}
