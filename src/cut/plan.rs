//! From a spec to a cutting plan: profiles, defaults, validation and the pre-stretch.
//!
//! The pre-stretch inverts Timoshenko's bilayer formula (linear in the mismatch strain) for
//! the strain that gives the target kappa (its gain scaled by the active sheet's
//! `curvature_gain_factor` when a calibration measured it), and spreads it over the strips with the paper's
//! profile `eps(r) = eps0 (r_max - r_min) / (r ln(r_max / r_min))` (Materials and Methods,
//! "Stretched Latex bilayers"); eps0 is chosen so that kappa(R) is the target, and the
//! imposed displacement is `delta = eps0 (r_max - r_min)`.
//!
//! Radii here are those of the flat sheet; the O(eps) shift of a material point between the
//! cut sheet and the stretched one is neglected, as the paper does. The ribbon is required
//! to lie inside the unstretched slit band, which the stretched band contains.

use crate::error::{Error, Result};
use crate::geom::ARC_MID_ANGLE_RAD;
use crate::profile::{Laser, Material, ProfileSet};
use crate::spec::{CutSettings, Ribbon, Span, Spec};
use crate::theory::latex::LatexCurvature;
use crate::theory::timoshenko::{Bilayer, Ply};
use std::f64::consts::TAU;

/// Clear sheet outside the frame circle, on every side of the drawing.
pub(crate) const SHEET_MARGIN_MM: f64 = 5.0;
/// Room between the stretched strips' outer end and the frame, for the clamp and the
/// theta = 0 registration flag.
pub(crate) const FRAME_CLEARANCE_MM: f64 = 10.0;
/// Curvature variation across the ribbon above which the plan warns.
pub(crate) const KAPPA_VARIATION_WARN: f64 = 0.05;

/// Everything the strip and ribbon files are made from.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The spec's ribbon.
    pub ribbon: Ribbon,
    /// The laser profile.
    pub laser: Laser,
    /// The sheet that is slit and stretched.
    pub active: Material,
    /// The sheet glued on it.
    pub passive: Material,
    /// The stretched (active) and glued (passive) layers.
    pub bilayer: Bilayer,
    /// kappa(r) with eps0 chosen for kappa(R) = target.
    pub curvature: LatexCurvature,
    /// Inner end of the slits.
    pub r_min_mm: f64,
    /// Outer end of the slits.
    pub r_max_mm: f64,
    /// The slit pitch actually cut (the requested one rounded to a whole number of slits).
    pub pitch_rad: f64,
    /// Angle covered by the slits: 2 pi for a full ring of slits, else the arc plus one
    /// pitch beyond each end so the ribbon's end strips are strained like the others.
    pub slit_span_rad: f64,
    /// True when the slits go all round (no first or last slit).
    pub slits_closed: bool,
    /// Number of slits.
    pub slit_count: usize,
    /// Radius of the frame the stretched strips are clamped on.
    pub frame_radius_mm: f64,
    /// Side of the square drawing (and of the sheet to load).
    pub sheet_size_mm: f64,
    /// Direction of the middle of the ribbon (and of the slit fan).
    pub mid_angle_rad: f64,
    /// What the plan warns about.
    pub warnings: Vec<String>,
}

impl Plan {
    /// eps0, the average imposed strain of the strips.
    pub fn eps0(&self) -> f64 {
        self.curvature.profile.eps0
    }

    /// delta, the radial displacement imposed on the strips' outer ends.
    pub fn displacement_mm(&self) -> f64 {
        self.curvature.profile.displacement_mm()
    }

    /// The reference curvature kappa(r) the released bilayer takes at radius r; what the
    /// shell solver uses as the latex ribbon's radial reference curvature (eq. abbb with
    /// kappa depending on r).
    pub fn kappa_per_mm(&self, r_mm: f64) -> f64 {
        self.curvature.kappa_per_mm(r_mm)
    }

    /// The curvature profile itself, for the shell solver.
    pub fn curvature(&self) -> LatexCurvature {
        self.curvature
    }

    /// kappa at the inner edge, the midline and the outer edge of the ribbon.
    pub fn kappa_across_per_mm(&self) -> [f64; 3] {
        [
            self.kappa_per_mm(self.ribbon.inner_radius_mm()),
            self.kappa_per_mm(self.ribbon.mid_radius_mm),
            self.kappa_per_mm(self.ribbon.outer_radius_mm()),
        ]
    }

    /// (kappa(R - w/2) - kappa(R + w/2)) / kappa(R). Since eps ~ 1/r this is
    /// `R w / (R^2 - w^2/4)`: it depends on R/w only, not on r_min or r_max.
    pub fn kappa_variation(&self) -> f64 {
        let [inner, mid, outer] = self.kappa_across_per_mm();
        (inner - outer) / mid
    }

    /// Where the strip material cut at flat radius `r_mm` (in the band) sits once stretched,
    /// with the hub inside r_min held: `r + int_{r_min}^{r} eps dr'`
    /// `= r + delta ln(r / r_min) / ln(r_max / r_min)`; r_max goes to r_max + delta. The
    /// plan neglects this O(eps) shift (as the paper does) and keeps the ribbon inside the
    /// flat band, which the stretched one contains.
    pub fn stretched_radius_mm(&self, r_mm: f64) -> f64 {
        let r = r_mm.clamp(self.r_min_mm, self.r_max_mm);
        let u = self.displacement_mm() * (r / self.r_min_mm).ln()
            / (self.r_max_mm / self.r_min_mm).ln();
        r_mm + u
    }

    /// Strip width at r_min left standing between two slits.
    pub fn min_strip_width_mm(&self) -> f64 {
        self.r_min_mm * self.pitch_rad - self.laser.kerf_mm
    }

    /// The largest strain in the strips, at their inner end.
    pub fn max_strain(&self) -> f64 {
        self.curvature.profile.strain(self.r_min_mm)
    }

    /// The angles of the slits, in cutting order (counter-clockwise).
    pub(crate) fn slit_angles_rad(&self) -> Vec<f64> {
        if self.slits_closed {
            (0..self.slit_count)
                .map(|i| i as f64 * self.pitch_rad)
                .collect()
        } else {
            let first = self.mid_angle_rad - 0.5 * self.slit_span_rad;
            (0..self.slit_count)
                .map(|i| first + i as f64 * self.pitch_rad)
                .collect()
        }
    }
}

fn sheet_ply(kind_key: &str, m: &Material, thickness_override: Option<f64>) -> Result<Ply> {
    if m.kind != "sheet" {
        return Err(Error::invalid(
            kind_key,
            format!("{:?}", m.name),
            format!(
                "a sheet material (profile kind \"sheet\"); `{}` is a {}",
                m.name, m.kind
            ),
        ));
    }
    let t = match thickness_override.or(m.thickness_mm) {
        Some(t) => t,
        None => {
            return Err(Error::Missing {
                key: format!("{kind_key}_thickness_mm"),
                hint: format!(
                    "material `{}` has no thickness_mm; give the sheet thickness",
                    m.name
                ),
            })
        }
    };
    if !(t.is_finite() && t > 0.0 && m.young_mpa.is_finite() && m.young_mpa > 0.0) {
        return Err(Error::Profile {
            kind: "material".into(),
            name: m.name.clone(),
            message: format!(
                "thickness_mm = {t} and young_mpa = {} must be finite and > 0",
                m.young_mpa
            ),
        });
    }
    Ok(Ply {
        thickness_mm: t,
        young_mpa: m.young_mpa,
    })
}

/// The active sheet's calibrated gain over Timoshenko's (1 for an uncalibrated profile).
fn gain_factor(name: &str, m: &Material) -> Result<f64> {
    match m.curvature_gain_factor {
        None => Ok(1.0),
        Some(f) if f.is_finite() && f > 0.0 => Ok(f),
        Some(f) => Err(Error::Profile {
            kind: "material".into(),
            name: name.into(),
            message: format!(
                "curvature_gain_factor = {f} must be finite and > 0 (refit it with `ribbonfab calibrate fit`, or remove it for Timoshenko's gain)"
            ),
        }),
    }
}

fn check_laser(name: &str, l: &Laser) -> Result<()> {
    let bad = |message: String| Error::Profile {
        kind: "laser".into(),
        name: name.into(),
        message,
    };
    let colour_ok = |c: &str| {
        c.len() == 7 && c.starts_with('#') && c[1..].chars().all(|h| h.is_ascii_hexdigit())
    };
    if !(l.kerf_mm.is_finite() && (0.0..1.0).contains(&l.kerf_mm)) {
        return Err(bad(format!("kerf_mm = {} must be in [0, 1) mm", l.kerf_mm)));
    }
    if !(l.min_feature_mm.is_finite() && l.min_feature_mm > 0.0) {
        return Err(bad(format!(
            "min_feature_mm = {} must be > 0 mm",
            l.min_feature_mm
        )));
    }
    if !(0.01..=0.025).contains(&l.hairline_mm) {
        return Err(bad(format!(
            "hairline_mm = {} must be in [0.01, 0.025] mm (what laser software reads as a vector line)",
            l.hairline_mm
        )));
    }
    if !(l.bed_x_mm.is_finite() && l.bed_x_mm > 0.0 && l.bed_y_mm.is_finite() && l.bed_y_mm > 0.0) {
        return Err(bad("bed_x_mm and bed_y_mm must be > 0 mm".into()));
    }
    for (k, c) in [
        ("cut_colour", &l.cut_colour),
        ("score_colour", &l.score_colour),
    ] {
        if !colour_ok(c) {
            return Err(bad(format!("{k} = {c:?} must be #RRGGBB")));
        }
    }
    Ok(())
}

fn round_up(v: f64, step: f64) -> f64 {
    (v / step).ceil() * step
}

/// Make the cutting plan for `spec` (which must have a `[cut]` table).
pub fn plan(spec: &Spec, profiles: &ProfileSet) -> Result<Plan> {
    let cut: &CutSettings = spec.cut.as_ref().ok_or_else(|| Error::Missing {
        key: "cut".into(),
        hint: "the latex route needs a [cut] table (laser, active, passive, ...)".into(),
    })?;
    let ribbon = spec.ribbon.clone();
    let laser = profiles.laser(&cut.laser)?;
    check_laser(&cut.laser, &laser)?;
    let active = profiles.material(&cut.active)?;
    let passive = profiles.material(&cut.passive)?;
    let bilayer = Bilayer {
        first: sheet_ply("cut.active", &active, cut.active_thickness_mm)?,
        second: sheet_ply("cut.passive", &passive, cut.passive_thickness_mm)?,
    };
    let mut warnings = Vec::new();
    if let Some(t) = ribbon.thickness_mm {
        let h = bilayer.thickness_mm();
        if (t - h).abs() > 1e-9 {
            warnings.push(format!(
                "ribbon.thickness_mm = {t} mm disagrees with the two sheets ({h:.3} mm); the cut uses {h:.3} mm"
            ));
        }
    }
    let (r_min, r_max) = slit_band(&ribbon, cut, laser.kerf_mm)?;
    let slits = Slits::of(&ribbon, cut, &laser, r_min)?;
    let curvature = LatexCurvature::for_target_with_gain(
        bilayer,
        bilayer.gain_per_mm() * gain_factor(&cut.active, &active)?,
        [r_min, r_max],
        ribbon.mid_radius_mm,
        ribbon.kappa_per_mm,
    );
    check_strain(&ribbon, cut, &active, &curvature, r_min)?;
    let delta = curvature.profile.displacement_mm();
    let (frame_radius_mm, sheet_size_mm) = frame_and_sheet(&ribbon, cut, &laser, r_max + delta)?;
    let mut plan = Plan {
        ribbon,
        laser,
        active,
        passive,
        bilayer,
        curvature,
        r_min_mm: r_min,
        r_max_mm: r_max,
        pitch_rad: slits.pitch_rad,
        slit_span_rad: slits.span_rad,
        slits_closed: slits.closed,
        slit_count: slits.count,
        frame_radius_mm,
        sheet_size_mm,
        mid_angle_rad: slits.mid_angle_rad,
        warnings,
    };
    shape_warnings(&mut plan);
    Ok(plan)
}

/// The slit band `[r_min, r_max]`: the spec's, or the ribbon's kerf-compensated cut path with
/// a margin; the cut path must lie inside it.
fn slit_band(ribbon: &Ribbon, cut: &CutSettings, k: f64) -> Result<(f64, f64)> {
    let (r_in, r_out) = (ribbon.inner_radius_mm(), ribbon.outer_radius_mm());
    // The ribbon's kerf-compensated cut path must stay inside the band.
    let (need_lo, need_hi) = (r_in - 0.5 * k, r_out + 0.5 * k);
    if need_lo <= 0.0 {
        return Err(Error::invalid(
            "ribbon.width_mm",
            ribbon.width_mm,
            format!("the inner cut (R - w/2 - kerf/2 = {need_lo:.3} mm) must stay off the centre"),
        ));
    }
    // Default margin: half a width (the paper's example: 50..70 mm around 55..65 mm), but
    // never more than half the inner radius.
    let margin = (0.5 * ribbon.width_mm).max(2.0).min(0.5 * need_lo);
    let r_min = cut.r_min_mm.unwrap_or(need_lo - margin);
    let r_max = cut.r_max_mm.unwrap_or(need_hi + margin);
    if r_min >= r_max {
        return Err(Error::Conflict {
            first: "cut.r_min_mm".into(),
            second: "cut.r_max_mm".into(),
            why: format!("r_min_mm = {r_min} must be less than r_max_mm = {r_max}"),
        });
    }
    if r_min > need_lo + 1e-12 {
        return Err(Error::Conflict {
            first: "ribbon.width_mm".into(),
            second: "cut.r_min_mm".into(),
            why: format!(
                "the ribbon's inner cut at R - w/2 - kerf/2 = {need_lo:.3} mm lies inside the slit band's r_min_mm = {r_min}; use r_min_mm <= {need_lo:.3} or a narrower ribbon"
            ),
        });
    }
    if r_max < need_hi - 1e-12 {
        return Err(Error::Conflict {
            first: "ribbon.width_mm".into(),
            second: "cut.r_max_mm".into(),
            why: format!(
                "the ribbon's outer cut at R + w/2 + kerf/2 = {need_hi:.3} mm lies outside the slit band's r_max_mm = {r_max}; use r_max_mm >= {need_hi:.3} or a narrower ribbon"
            ),
        });
    }
    Ok((r_min, r_max))
}

/// The slit fan: a whole number of slits over the span, each strip wide enough to cut.
struct Slits {
    pitch_rad: f64,
    span_rad: f64,
    closed: bool,
    count: usize,
    mid_angle_rad: f64,
}

impl Slits {
    fn of(ribbon: &Ribbon, cut: &CutSettings, laser: &Laser, r_min: f64) -> Result<Slits> {
        let k = laser.kerf_mm;
        // Pitch: strips about w/5 wide at the midline (fine against the ribbon, as the paper's
        // "every small angle"), and at least twice what the kerf and the minimum feature allow
        // at r_min, where strips are narrowest.
        let pitch_min_rad = (k + laser.min_feature_mm) / r_min;
        let requested = match cut.strip_pitch_deg {
            Some(d) => {
                let p = d.to_radians();
                if p < pitch_min_rad {
                    return Err(Error::invalid(
                        "cut.strip_pitch_deg",
                        d,
                        format!(
                            "at least {:.4} deg: at r_min_mm = {r_min} the strips (r_min dtheta - kerf {k} mm) must be at least the laser's min_feature_mm = {} mm",
                            pitch_min_rad.to_degrees(),
                            laser.min_feature_mm
                        ),
                    ));
                }
                p
            }
            None => (ribbon.width_mm / (5.0 * ribbon.mid_radius_mm)).max(2.0 * pitch_min_rad),
        };
        let (closed, span_rad, mid_angle_rad) = match ribbon.span {
            Span::Closed => (true, TAU, 0.0),
            Span::Arc { opening_rad } => {
                let s = opening_rad + 2.0 * requested;
                if s >= TAU - 0.5 * requested {
                    (true, TAU, ARC_MID_ANGLE_RAD)
                } else {
                    (false, s, ARC_MID_ANGLE_RAD)
                }
            }
        };
        let intervals = ((span_rad / requested).round() as usize).max(1);
        let pitch_rad = span_rad / intervals as f64;
        let count = if closed { intervals } else { intervals + 1 };
        // Rounding to whole slits can shrink the pitch a little below the kerf limit.
        if r_min * pitch_rad - k < laser.min_feature_mm {
            return Err(Error::invalid(
                "cut.strip_pitch_deg",
                requested.to_degrees(),
                format!(
                    "rounded to {:.4} deg for a whole number of slits, the strips at r_min are {:.3} mm, below min_feature_mm = {} mm; use a larger pitch",
                    pitch_rad.to_degrees(),
                    r_min * pitch_rad - k,
                    laser.min_feature_mm
                ),
            ));
        }
        if closed && count < 3 {
            return Err(Error::invalid(
                "cut.strip_pitch_deg",
                requested.to_degrees(),
                "at most 120 deg for a ring of slits",
            ));
        }
        Ok(Slits {
            pitch_rad,
            span_rad,
            closed,
            count,
            mid_angle_rad,
        })
    }
}

/// The strain at r_min must stay within the active sheet's limit.
fn check_strain(
    ribbon: &Ribbon,
    cut: &CutSettings,
    active: &Material,
    curvature: &LatexCurvature,
    r_min: f64,
) -> Result<()> {
    let max_strain = curvature.profile.strain(r_min);
    if let Some(limit) = active.max_strain {
        if max_strain > limit {
            return Err(Error::invalid(
                "ribbon.kappa_per_mm",
                ribbon.kappa_per_mm,
                format!(
                    "it needs a strain of {max_strain:.3} at r_min, beyond the `{}` limit max_strain = {limit}; lower kappa, or use thicker sheets",
                    cut.active
                ),
            ));
        }
    }
    Ok(())
}

/// The frame radius (room for the strips stretched to `stretched_mm`, the clamp and the flag)
/// and the square sheet around it, which must fit the laser's bed.
fn frame_and_sheet(
    ribbon: &Ribbon,
    cut: &CutSettings,
    laser: &Laser,
    stretched_mm: f64,
) -> Result<(f64, f64)> {
    let frame_min = stretched_mm + FRAME_CLEARANCE_MM;
    let frame_radius_mm = match cut.frame_radius_mm {
        Some(f) if f < frame_min => {
            return Err(Error::invalid(
                "cut.frame_radius_mm",
                f,
                format!(
                    "at least r_max + delta + {FRAME_CLEARANCE_MM} mm = {frame_min:.3} mm (room for the stretched strips, the clamp and the registration flag)"
                ),
            ))
        }
        Some(f) => f,
        None => round_up(frame_min + 5.0, 5.0),
    };
    let sheet_size_mm = 2.0 * (frame_radius_mm + SHEET_MARGIN_MM);
    let bed = laser.bed_x_mm.min(laser.bed_y_mm);
    if sheet_size_mm > bed {
        // Name the key that made the sheet large: the frame if given, else the band's
        // outer radius if given, else the ribbon itself.
        let (key, value) = match (cut.frame_radius_mm, cut.r_max_mm) {
            (Some(f), _) => ("cut.frame_radius_mm", f),
            (None, Some(r)) => ("cut.r_max_mm", r),
            (None, None) => ("ribbon.mid_radius_mm", ribbon.mid_radius_mm),
        };
        return Err(Error::invalid(
            key,
            value,
            format!(
                "the sheet ({sheet_size_mm:.1} mm square: frame radius {frame_radius_mm:.1} mm + {SHEET_MARGIN_MM} mm margin) must fit the `{}` bed ({} x {} mm): frame_radius_mm <= {:.1} mm",
                cut.laser,
                laser.bed_x_mm,
                laser.bed_y_mm,
                0.5 * bed - SHEET_MARGIN_MM
            ),
        ));
    }
    Ok((frame_radius_mm, sheet_size_mm))
}

/// Warnings about the released shape: kappa varying across the ribbon, strips wide against it.
fn shape_warnings(plan: &mut Plan) {
    let k = plan.laser.kerf_mm;
    let var = plan.kappa_variation();
    if var > KAPPA_VARIATION_WARN {
        let [ki, _, ko] = plan.kappa_across_per_mm();
        plan.warnings.push(format!(
            "the curvature varies by {:.1}% across the ribbon (kappa = {ki:.4} 1/mm at R - w/2, {ko:.4} 1/mm at R + w/2), above {:.0}%. The strain goes as 1/r, so this is set by R/w alone (about w/R): a narrower ribbon, or a larger R, reduces it; a band with r_min/r_max closer to 1 forces that",
            100.0 * var,
            100.0 * KAPPA_VARIATION_WARN
        ));
    }
    let strip_mid_mm = plan.ribbon.mid_radius_mm * plan.pitch_rad - k;
    if strip_mid_mm > plan.ribbon.width_mm {
        plan.warnings.push(format!(
            "the strips are {strip_mid_mm:.2} mm wide at R, wider than the ribbon ({} mm): the strain is no longer radial on the ribbon's scale; use a smaller strip_pitch_deg",
            plan.ribbon.width_mm
        ));
    }
}
