//! Range checks that need nothing but the spec itself. Checks that need a profile (bed size,
//! layer limits, temperatures) live with the plan that loads the profile.

use super::raw::{self, InitialToml};
use super::{CutSettings, Initial, PrintSettings, Ribbon, Route, SolverSettings, Span, Spec};
use crate::error::{Error, Result};

/// A non-fatal remark about the spec, printed by the CLI.
#[derive(Debug, Clone, PartialEq)]
pub struct Warning(pub String);

impl std::fmt::Display for Warning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

/// A finite number strictly inside (lo, hi) or within [lo, hi] as flagged.
pub(crate) fn check_range(
    key: &str,
    v: f64,
    lo: f64,
    hi: f64,
    lo_incl: bool,
    hi_incl: bool,
    unit: &str,
) -> Result<f64> {
    let lo_ok = if lo_incl { v >= lo } else { v > lo };
    let hi_ok = if hi_incl { v <= hi } else { v < hi };
    if !v.is_finite() || !lo_ok || !hi_ok {
        let l = if lo_incl { "[" } else { "(" };
        let h = if hi_incl { "]" } else { ")" };
        let hi_s = if hi.is_infinite() {
            "inf".to_string()
        } else {
            format!("{hi}")
        };
        return Err(Error::invalid(
            key,
            v,
            format!("expected a finite value in {l}{lo}, {hi_s}{h}{unit}"),
        ));
    }
    Ok(v)
}

fn positive(key: &str, v: f64, unit: &str) -> Result<f64> {
    check_range(key, v, 0.0, f64::INFINITY, false, false, unit)
}

fn name_ok(key: &str, v: &str) -> Result<String> {
    let ok = !v.is_empty()
        && v.chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_' || c == '.')
        && !v.starts_with('.');
    if !ok {
        return Err(Error::invalid(
            key,
            format!("{v:?}"),
            "a profile name of letters, digits, '-', '_' (the file name without .toml)",
        ));
    }
    Ok(v.to_string())
}

/// Validate a parsed spec file: each table by its own check, then the checks across tables.
pub(crate) fn validate(raw: &raw::SpecFile, origin: &str) -> Result<(Spec, Vec<Warning>)> {
    let r = raw.ribbon.as_ref().ok_or_else(|| Error::Missing {
        key: "ribbon".into(),
        hint: format!("{origin} needs a [ribbon] table with mid_radius_mm, width_mm, kappa_per_mm and opening_deg or closed = true"),
    })?;
    let ribbon = validate_ribbon(r)?;
    let print = raw.print.as_ref().map(validate_print).transpose()?;
    let cut = raw.cut.as_ref().map(validate_cut).transpose()?;
    let solver = match &raw.solver {
        Some(s) => validate_solver(s)?,
        None => SolverSettings::default(),
    };
    let warnings = print
        .as_ref()
        .zip(ribbon.thickness_mm)
        .and_then(|(p, t)| layers_disagree(p, t))
        .into_iter()
        .collect();
    Ok((
        Spec {
            name: match &raw.name {
                Some(n) => {
                    crate::io::check_name("name", n)?;
                    n.clone()
                }
                None => String::new(),
            },
            ribbon,
            print,
            cut,
            solver,
            source: None,
        },
        warnings,
    ))
}

/// The warning when the spec gives both a thickness and the printed layers and they differ:
/// the layers win.
fn layers_disagree(p: &PrintSettings, t: f64) -> Option<Warning> {
    let n = p.active_layers?;
    let layers = p.passive_layer_mm + n as f64 * p.active_layer_mm;
    ((layers - t).abs() > 1e-9).then(|| {
        Warning(format!(
            "ribbon.thickness_mm = {t} mm disagrees with the printed layers ({} + {n} x {} = {layers:.3} mm); the print uses {layers:.3} mm",
            p.passive_layer_mm, p.active_layer_mm
        ))
    })
}

/// `[ribbon]`: the geometry, the curvature and the optional material overrides.
fn validate_ribbon(r: &raw::RibbonToml) -> Result<Ribbon> {
    let need = |k: &str, v: Option<f64>| {
        v.ok_or_else(|| Error::Missing {
            key: format!("ribbon.{k}"),
            hint: "required".into(),
        })
    };
    let radius = positive(
        "ribbon.mid_radius_mm",
        need("mid_radius_mm", r.mid_radius_mm)?,
        " mm",
    )?;
    let width = need("width_mm", r.width_mm)?;
    if !width.is_finite() || width <= 0.0 {
        return Err(Error::invalid(
            "ribbon.width_mm",
            width,
            "expected a finite width > 0 mm",
        ));
    }
    if width >= 2.0 * radius {
        return Err(Error::invalid(
            "ribbon.width_mm",
            width,
            format!(
                "the width must be less than 2 x mid_radius_mm = {} mm (the inner edge would reach the centre)",
                2.0 * radius
            ),
        ));
    }
    let span = validate_span(r)?;
    let kappa = validate_kappa(r, width)?;
    let thickness = match r.thickness_mm {
        Some(t) => {
            let t = positive("ribbon.thickness_mm", t, " mm")?;
            if t >= width {
                return Err(Error::invalid(
                    "ribbon.thickness_mm",
                    t,
                    format!("a thin ribbon needs thickness < width ({width} mm)"),
                ));
            }
            Some(t)
        }
        None => None,
    };
    let poisson = r
        .poisson
        .map(|p| check_range("ribbon.poisson", p, 0.0, 0.5, true, true, ""))
        .transpose()?;
    let young = r
        .young_mpa
        .map(|y| positive("ribbon.young_mpa", y, " MPa"))
        .transpose()?;
    Ok(Ribbon {
        mid_radius_mm: radius,
        width_mm: width,
        span,
        thickness_mm: thickness,
        kappa_per_mm: kappa,
        poisson,
        young_mpa: young,
    })
}

/// `opening_deg` or `closed = true`, exactly one of them.
fn validate_span(r: &raw::RibbonToml) -> Result<Span> {
    Ok(match (r.closed, r.opening_deg) {
        (Some(true), Some(_)) => {
            return Err(Error::Conflict {
                first: "ribbon.closed".into(),
                second: "ribbon.opening_deg".into(),
                why: "a closed ring has no opening angle; remove one of them".into(),
            })
        }
        (Some(true), None) => Span::Closed,
        (_, Some(deg)) => {
            let d = check_range("ribbon.opening_deg", deg, 0.0, 360.0, false, false, " deg")
                .map_err(|_| {
                    Error::invalid(
                        "ribbon.opening_deg",
                        deg,
                        "expected an opening in (0, 360) deg; use `closed = true` for a full ring",
                    )
                })?;
            Span::Arc {
                opening_rad: d.to_radians(),
            }
        }
        (_, None) => {
            return Err(Error::Missing {
                key: "ribbon.opening_deg".into(),
                hint: "give the arc's opening angle, or `closed = true` for a ring".into(),
            })
        }
    })
}

/// The radial reference curvature, given as `kappa_per_mm` or as `kappa_w` (either way,
/// kappa w up to 4 pi).
fn validate_kappa(r: &raw::RibbonToml, width: f64) -> Result<f64> {
    Ok(match (r.kappa_per_mm, r.kappa_w) {
        (Some(_), Some(_)) => {
            return Err(Error::Conflict {
                first: "ribbon.kappa_per_mm".into(),
                second: "ribbon.kappa_w".into(),
                why: "give the curvature one way only".into(),
            })
        }
        (Some(k), None) => check_range(
            "ribbon.kappa_per_mm",
            k,
            0.0,
            4.0 * std::f64::consts::PI / width,
            false,
            true,
            " 1/mm (kappa * w up to 4 pi)",
        )?,
        (None, Some(kw)) => {
            check_range(
                "ribbon.kappa_w",
                kw,
                0.0,
                4.0 * std::f64::consts::PI,
                false,
                true,
                " rad",
            )?;
            kw / width
        }
        (None, None) => return Err(Error::Missing {
            key: "ribbon.kappa_per_mm".into(),
            hint:
                "give the radial reference curvature as kappa_per_mm or as kappa_w = kappa * width"
                    .into(),
        }),
    })
}

fn validate_print(p: &raw::PrintToml) -> Result<PrintSettings> {
    let passive = positive(
        "print.passive_layer_mm",
        p.passive_layer_mm.unwrap_or(0.15),
        " mm",
    )?;
    let active = positive(
        "print.active_layer_mm",
        p.active_layer_mm.unwrap_or(0.05),
        " mm",
    )?;
    let layers = match p.active_layers {
        Some(n) if !(1..=50).contains(&n) => {
            return Err(Error::invalid(
                "print.active_layers",
                n,
                "expected an integer in [1, 50]; omit it to derive it from kappa",
            ))
        }
        Some(n) => Some(n as u32),
        None => None,
    };
    let centre = match &p.centre_mm {
        None => None,
        Some(v) if v.len() == 2 && v.iter().all(|x| x.is_finite()) => Some([v[0], v[1]]),
        Some(v) => {
            return Err(Error::invalid(
                "print.centre_mm",
                format!("{v:?}"),
                "expected two finite numbers [x, y] in mm",
            ))
        }
    };
    let strain = |key: &str, v: Option<f64>| -> Result<Option<f64>> {
        v.map(|s| {
            check_range(
                key,
                s,
                -0.9,
                0.0,
                true,
                true,
                " (a shrink strain is negative)",
            )
        })
        .transpose()
    };
    Ok(PrintSettings {
        printer: name_ok(
            "print.printer",
            p.printer.as_deref().unwrap_or("prusa-mk3s"),
        )?,
        material: name_ok("print.material", p.material.as_deref().unwrap_or("pla"))?,
        passive_layer_mm: passive,
        active_layer_mm: active,
        active_layers: layers,
        centre_mm: centre,
        extrusion_width_mm: p
            .extrusion_width_mm
            .map(|w| positive("print.extrusion_width_mm", w, " mm"))
            .transpose()?,
        nozzle_temp_c: p
            .nozzle_temp_c
            .map(|t| positive("print.nozzle_temp_c", t, " C"))
            .transpose()?,
        bed_temp_c: p
            .bed_temp_c
            .map(|t| check_range("print.bed_temp_c", t, 0.0, f64::INFINITY, true, false, " C"))
            .transpose()?,
        print_speed_mm_s: p
            .print_speed_mm_s
            .map(|v| positive("print.print_speed_mm_s", v, " mm/s"))
            .transpose()?,
        first_layer_speed_mm_s: p
            .first_layer_speed_mm_s
            .map(|v| positive("print.first_layer_speed_mm_s", v, " mm/s"))
            .transpose()?,
        active_strain: strain("print.active_strain", p.active_strain)?,
        passive_strain: strain("print.passive_strain", p.passive_strain)?,
    })
}

fn validate_cut(c: &raw::CutToml) -> Result<CutSettings> {
    let opt_pos = |key: &str, v: Option<f64>| v.map(|x| positive(key, x, " mm")).transpose();
    let pitch = c
        .strip_pitch_deg
        .map(|d| check_range("cut.strip_pitch_deg", d, 0.0, 90.0, false, true, " deg"))
        .transpose()?;
    let r_min = opt_pos("cut.r_min_mm", c.r_min_mm)?;
    let r_max = opt_pos("cut.r_max_mm", c.r_max_mm)?;
    if let (Some(a), Some(b)) = (r_min, r_max) {
        if a >= b {
            return Err(Error::Conflict {
                first: "cut.r_min_mm".into(),
                second: "cut.r_max_mm".into(),
                why: format!("r_min_mm = {a} must be less than r_max_mm = {b}"),
            });
        }
    }
    Ok(CutSettings {
        laser: name_ok("cut.laser", c.laser.as_deref().unwrap_or("generic"))?,
        active: name_ok("cut.active", c.active.as_deref().unwrap_or("latex"))?,
        passive: name_ok("cut.passive", c.passive.as_deref().unwrap_or("latex"))?,
        strip_pitch_deg: pitch,
        r_min_mm: r_min,
        r_max_mm: r_max,
        frame_radius_mm: opt_pos("cut.frame_radius_mm", c.frame_radius_mm)?,
        active_thickness_mm: opt_pos("cut.active_thickness_mm", c.active_thickness_mm)?,
        passive_thickness_mm: opt_pos("cut.passive_thickness_mm", c.passive_thickness_mm)?,
    })
}

/// The most polygon seeds `solver.extra_seeds` may add.
const MAX_EXTRA_SEEDS: i64 = 8;

fn validate_solver(s: &raw::SolverToml) -> Result<SolverSettings> {
    let mut out = SolverSettings {
        resolution_given: s.target_triangles.is_some() || s.mesh_size_mm.is_some(),
        ..SolverSettings::default()
    };
    if let Some(n) = s.target_triangles {
        if !(50..=2_000_000).contains(&n) {
            return Err(Error::invalid(
                "solver.target_triangles",
                n,
                "expected an integer in [50, 2000000]",
            ));
        }
        out.target_triangles = n as usize;
    }
    if let Some(h) = s.mesh_size_mm {
        if s.target_triangles.is_some() {
            return Err(Error::Conflict {
                first: "solver.target_triangles".into(),
                second: "solver.mesh_size_mm".into(),
                why: "give the mesh resolution one way only".into(),
            });
        }
        out.mesh_size_mm = Some(positive("solver.mesh_size_mm", h, " mm")?);
    }
    if let Some(t) = s.tolerance {
        out.tolerance = check_range("solver.tolerance", t, 0.0, 1.0, false, false, "")?;
    }
    if let Some(n) = s.max_iterations {
        if !(1..=100_000).contains(&n) {
            return Err(Error::invalid(
                "solver.max_iterations",
                n,
                "expected an integer in [1, 100000]",
            ));
        }
        out.max_iterations = n as usize;
    }
    if let Some(t) = s.tolerance_overcurvature {
        out.tolerance_overcurvature = Some(check_range(
            "solver.tolerance_overcurvature",
            t,
            0.0,
            0.5,
            false,
            true,
            " (relative)",
        )?);
    }
    if let Some(y) = s.young_mpa {
        out.young_mpa = Some(positive("solver.young_mpa", y, " MPa")?);
    }
    out.route = s.route.as_deref().map(validate_route).transpose()?;
    out.graded = match s.grading.as_deref() {
        None | Some("uniform") => false,
        Some("corners") => true,
        Some(o) => {
            return Err(Error::invalid(
                "solver.grading",
                format!("{o:?}"),
                "expected \"uniform\" (equal columns) or \"corners\" (columns graded at each faceted state's corners)",
            ))
        }
    };
    out.as_built = s.as_built.unwrap_or(false);
    if let Some(n) = s.extra_seeds {
        if !(0..=MAX_EXTRA_SEEDS).contains(&n) {
            return Err(Error::invalid(
                "solver.extra_seeds",
                n,
                format!("expected a number of polygon seeds in [0, {MAX_EXTRA_SEEDS}] (each one more solve)"),
            ));
        }
        out.extra_seeds = n as usize;
    }
    if let Some(levels) = &s.rank_refinement {
        out.rank_refinement = validate_rank_refinement(levels)?;
    }
    if let Some(g) = s.rank_within {
        out.rank_within = check_range(
            "solver.rank_within",
            g,
            0.0,
            1.0,
            false,
            true,
            " (relative)",
        )?;
    }
    out.auto_initial = s.initial.is_none();
    out.initial = s
        .initial
        .as_ref()
        .map_or(Ok(Initial::Flat), validate_initial)?;
    Ok(out)
}

/// The finest re-solve `solver.rank_refinement` may ask for, in target meshes.
const MAX_RANK_REFINEMENT: f64 = 16.0;

/// `solver.rank_refinement`: increasing triangle factors above 1, at most
/// [`MAX_RANK_REFINEMENT`] (each level is one more solve per close state).
fn validate_rank_refinement(levels: &[f64]) -> Result<Vec<f64>> {
    let mut last = 1.0;
    for &f in levels {
        if !(f.is_finite() && f > last && f <= MAX_RANK_REFINEMENT) {
            return Err(Error::invalid(
                "solver.rank_refinement",
                format!("{levels:?}"),
                format!("expected increasing factors of target_triangles, each above the previous (above 1 for the first) and at most {MAX_RANK_REFINEMENT}, e.g. [2.0] or [2.0, 4.0]"),
            ));
        }
        last = f;
    }
    Ok(levels.to_vec())
}

/// `solver.route`: which fabricated curvature the prediction uses.
fn validate_route(route: &str) -> Result<Route> {
    Ok(match route {
        "target" => Route::Target,
        "print" => Route::Print,
        "cut" => Route::Cut,
        o => {
            return Err(Error::invalid(
                "solver.route",
                format!("{o:?}"),
                "expected \"target\", \"print\" or \"cut\"",
            ))
        }
    })
}

/// `solver.initial`: a named start, `{ lobes = n }` or `{ polygon = n }`.
fn validate_initial(initial: &InitialToml) -> Result<Initial> {
    Ok(match initial {
        InitialToml::Name(n) => match n.as_str() {
            "flat" => Initial::Flat,
            "toroidal" => Initial::Toroidal,
            "overcurved" => Initial::Overcurved,
            o => return Err(Error::invalid(
                "solver.initial",
                format!("{o:?}"),
                "expected \"flat\", \"toroidal\", \"overcurved\", { lobes = n } or { polygon = n }",
            )),
        },
        InitialToml::Lobes(l) => {
            if !(1..=64).contains(&l.lobes) {
                return Err(Error::invalid(
                    "solver.initial.lobes",
                    l.lobes,
                    "expected an integer in [1, 64]",
                ));
            }
            let a = l
                .amplitude_mm
                .map(|a| positive("solver.initial.amplitude_mm", a, " mm"))
                .transpose()?;
            Initial::Lobes {
                lobes: l.lobes as u32,
                amplitude_mm: a,
            }
        }
        InitialToml::Polygon(p) => {
            if !(1..=256).contains(&p.polygon) {
                return Err(Error::invalid(
                    "solver.initial.polygon",
                    p.polygon,
                    "expected a number of sides in [1, 256]",
                ));
            }
            Initial::Polygon {
                sides: p.polygon as u32,
            }
        }
    })
}
