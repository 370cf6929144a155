//! What the routes and the user's limits allow: the print's layer stacks (their kappa is
//! discrete in the layer count, continuous in the active strain the material reaches), the
//! cut's pre-stretch, the bed or laser sheet, the widest ribbon and the thickness range.
//! Every refusal names the limit that binds and the nearest target that can be made.

use super::target::{Limits, Make, Target};
use crate::error::{Error, Result};
use crate::print::plan::bilayer_kappa_per_mm;
use crate::profile::ProfileSet;

/// The layer heights tried when `[print]` names none (mm): the examples' stack first, then
/// thinner ones down to what the MK3S lays reliably.
const PASSIVE_MM: [f64; 5] = [0.15, 0.12, 0.10, 0.08, 0.06];
const ACTIVE_MM: [f64; 3] = [0.05, 0.04, 0.03];
const LAYERS: std::ops::RangeInclusive<u32> = 1..=12;

/// One printable bilayer: the `[print]` keys the design writes, and what they give.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Stack {
    /// `print.passive_layer_mm`.
    pub passive_layer_mm: f64,
    /// `print.active_layer_mm`.
    pub active_layer_mm: f64,
    /// `print.active_layers`.
    pub active_layers: u32,
    /// `print.active_strain`: the along-line shrink the active layers are printed for.
    pub active_strain: f64,
    /// Total thickness.
    pub thickness_mm: f64,
}

/// Which stack to prefer among those that give the curvature.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Prefer {
    /// The usual heights and the material's default strain (a torus: any thickness will do).
    Usual,
    /// The thinnest stack (a polygon: faceting needs R t kappa^2 small, eq. trans1/trans2).
    Thin,
}

/// The material and printer numbers the stacks depend on.
#[derive(Debug, Clone)]
pub struct PrintRoute {
    passive_strain: f64,
    default_active_strain: f64,
    strain_range: [f64; 2],
    layer_range: [f64; 2],
    passive_given: Option<f64>,
    active_given: Option<f64>,
    /// The printer's bed (x, y), mm.
    pub bed_mm: [f64; 2],
    /// The printer's bead width: the margin the plan keeps around a part.
    pub bead_mm: f64,
    /// The printer's display name.
    pub printer_name: String,
    material_name: String,
}

fn table_str<'a>(t: &'a toml::Table, key: &str, default: &'a str) -> &'a str {
    t.get(key).and_then(|v| v.as_str()).unwrap_or(default)
}

fn table_f64(t: &toml::Table, key: &str) -> Option<f64> {
    t.get(key)
        .and_then(|v| v.as_float().or_else(|| v.as_integer().map(|i| i as f64)))
}

impl PrintRoute {
    /// The print route of `target`, from its printer and material profiles.
    pub fn load(target: &Target, profiles: &ProfileSet) -> Result<PrintRoute> {
        let printer = profiles.printer(table_str(&target.print, "printer", "prusa-mk3s"))?;
        let mat_name = table_str(&target.print, "material", "pla");
        let mat = profiles.material(mat_name)?;
        let need = |key: &str, v: Option<f64>| {
            v.ok_or_else(|| Error::Profile {
                kind: "material".into(),
                name: mat_name.into(),
                message: format!("`{key}` is needed to design a print with it"),
            })
        };
        let default_active = need("active_strain", mat.active_strain)?;
        let passive = table_f64(&target.print, "passive_strain")
            .map_or_else(|| need("passive_strain", mat.passive_strain), Ok)?;
        let lo = mat.active_strain_min.unwrap_or(default_active);
        let hi = mat.active_strain_max.unwrap_or(default_active);
        Ok(PrintRoute {
            passive_strain: passive,
            default_active_strain: default_active,
            strain_range: [lo.min(hi), lo.max(hi)],
            layer_range: [printer.min_layer_height_mm, printer.max_layer_height_mm],
            passive_given: table_f64(&target.print, "passive_layer_mm"),
            active_given: table_f64(&target.print, "active_layer_mm"),
            bed_mm: [printer.bed_x_mm, printer.bed_y_mm],
            bead_mm: printer
                .extrusion_width_mm
                .unwrap_or(1.125 * printer.nozzle_diameter_mm),
            printer_name: printer.name.clone(),
            material_name: mat_name.into(),
        })
    }

    /// Every layer stack the printer lays and the thickness limits allow, with its
    /// curvature per unit mismatch strain.
    fn stacks(&self, limits: &Limits) -> Vec<(f64, f64, u32, f64)> {
        let passive: Vec<f64> = self.passive_given.map_or(PASSIVE_MM.to_vec(), |p| vec![p]);
        let active: Vec<f64> = self.active_given.map_or(ACTIVE_MM.to_vec(), |a| vec![a]);
        let [lmin, lmax] = self.layer_range;
        let [tmin, tmax] = limits.thickness_mm.unwrap_or([0.0, f64::INFINITY]);
        let mut out = Vec::new();
        for &p in passive.iter().filter(|&&p| p >= lmin && p <= lmax) {
            for &a in active.iter().filter(|&&a| a >= lmin && a <= lmax) {
                for n in LAYERS {
                    let t = p + n as f64 * a;
                    if t >= tmin - 1e-12 && t <= tmax + 1e-12 {
                        out.push((p, a, n, bilayer_kappa_per_mm(p, 1.0, n as f64 * a, 0.0)));
                    }
                }
            }
        }
        out
    }

    /// The stack that gives `kappa` exactly (the active strain is solved for; Timoshenko's
    /// formula is linear in it), preferring as `prefer` says. Infeasible when no stack within
    /// the limits reaches it: the error gives the reachable range.
    pub fn stack_for(&self, kappa: f64, limits: &Limits, prefer: Prefer) -> Result<Stack> {
        let [smin, smax] = self.strain_range;
        let usual = |p: f64, a: f64| (p - PASSIVE_MM[0]).abs() + (a - ACTIVE_MM[0]).abs() > 1e-12;
        let mut best: Option<(Stack, (f64, f64))> = None;
        for (p, a, n, gain) in self.stacks(limits) {
            let strain = self.passive_strain - kappa / gain;
            if strain < smin - 1e-12 || strain > smax + 1e-12 {
                continue;
            }
            let s = Stack {
                passive_layer_mm: p,
                active_layer_mm: a,
                active_layers: n,
                active_strain: strain,
                thickness_mm: p + n as f64 * a,
            };
            let off = (strain - self.default_active_strain).abs();
            let key = match prefer {
                Prefer::Usual => (if usual(p, a) { 1.0 } else { 0.0 }, off),
                Prefer::Thin => (s.thickness_mm, off),
            };
            if best.as_ref().is_none_or(|(_, k)| key < *k) {
                best = Some((s, key));
            }
        }
        best.map(|b| b.0)
            .ok_or_else(|| self.unreachable(kappa, limits))
    }

    /// The stack for `kappa` whose thickness is nearest `stack`'s: its own layers with the
    /// active strain re-solved when the strain range allows (Timoshenko's formula is linear
    /// in it), else the nearest thickness whose layer split reaches `kappa`. A polygon's R/w
    /// search holds t and kappa w, so its count moves with R/w alone (eq. theta).
    /// Infeasible when no stack within the limits reaches `kappa`.
    pub fn stack_near(&self, stack: &Stack, kappa: f64, limits: &Limits) -> Result<Stack> {
        let [smin, smax] = self.strain_range;
        let same = |p: f64, a: f64, n: u32| {
            (p - stack.passive_layer_mm).abs() + (a - stack.active_layer_mm).abs() < 1e-12
                && n == stack.active_layers
        };
        let mut best: Option<(Stack, (f64, u8, f64))> = None;
        for (p, a, n, gain) in self.stacks(limits) {
            let strain = self.passive_strain - kappa / gain;
            if strain < smin - 1e-12 || strain > smax + 1e-12 {
                continue;
            }
            let t = p + n as f64 * a;
            let key = (
                (t - stack.thickness_mm).abs(),
                u8::from(!same(p, a, n)),
                (strain - self.default_active_strain).abs(),
            );
            if best.as_ref().is_none_or(|(_, k)| key < *k) {
                best = Some((
                    Stack {
                        passive_layer_mm: p,
                        active_layer_mm: a,
                        active_layers: n,
                        active_strain: strain,
                        thickness_mm: t,
                    },
                    key,
                ));
            }
        }
        best.map(|b| b.0)
            .ok_or_else(|| self.unreachable(kappa, limits))
    }

    /// The curvature range the stacks reach within the limits.
    pub fn kappa_range(&self, limits: &Limits) -> Option<[f64; 2]> {
        let [smin, smax] = self.strain_range;
        let (dmin, dmax) = (self.passive_strain - smax, self.passive_strain - smin);
        let st = self.stacks(limits);
        let lo = st.iter().map(|s| s.3 * dmin).fold(f64::INFINITY, f64::min);
        let hi = st.iter().map(|s| s.3 * dmax).fold(0.0, f64::max);
        (lo.is_finite() && hi > 0.0).then_some([lo, hi])
    }

    fn unreachable(&self, kappa: f64, limits: &Limits) -> Error {
        let [smin, smax] = self.strain_range;
        let limit = if limits.thickness_mm.is_some() {
            "limits.thickness_mm"
        } else {
            "print.active_strain"
        };
        let why = format!(
            "kappa = {kappa:.4} /mm (tube radius {:.2} mm) needs a {} bilayer beyond the active strain {smin}..{smax} of `{}` on the {}'s layers{}",
            1.0 / kappa,
            self.material_name,
            self.material_name,
            self.printer_name,
            limits
                .thickness_mm
                .map_or(String::new(), |[a, b]| format!(" within {a}..{b} mm"))
        );
        let nearest = match self.kappa_range(limits) {
            Some([lo, hi]) => format!(
                "tube radius {:.2} to {:.2} mm (kappa {lo:.4} to {hi:.4} /mm)",
                1.0 / hi,
                1.0 / lo
            ),
            None => "none: widen limits.thickness_mm".into(),
        };
        Error::Infeasible {
            limit: limit.into(),
            why,
            nearest,
        }
    }

    /// The largest mid-radius of a ring or arc whose outer radius `R + w/2` fits the bed
    /// with a bead of margin, for a width `w = R / r_over_w`.
    pub fn max_mid_radius_mm(&self, r_over_w: f64) -> f64 {
        let side = self.bed_mm[0].min(self.bed_mm[1]) - 2.0 * self.bead_mm;
        0.5 * side / (1.0 + 0.5 / r_over_w)
    }
}

/// The widest ribbon the limits allow.
pub fn max_width_mm(limits: &Limits) -> f64 {
    limits.max_width_mm.unwrap_or(f64::INFINITY)
}

/// The cut route's largest curvature: the pre-stretch the sheet takes bounds it. Found by
/// bisection on the cut plan itself (it accepts or refuses a kappa), starting from `kappa`.
pub fn cut_kappa_max(spec_for: &dyn Fn(f64) -> Result<bool>, kappa: f64) -> Result<f64> {
    let (mut lo, mut hi) = (kappa, kappa);
    while !spec_for(lo)? {
        lo *= 0.5;
        if lo < 1e-6 {
            return Ok(0.0);
        }
    }
    if lo < kappa {
        hi = 2.0 * lo;
    } else {
        while spec_for(hi)? && hi < 1e3 {
            hi *= 2.0;
        }
    }
    for _ in 0..30 {
        let mid = 0.5 * (lo + hi);
        if spec_for(mid)? {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(lo)
}

/// The route name as a spec's `[solver] route` spells it.
pub fn route_key(make: Make) -> &'static str {
    match make {
        Make::Print => "print",
        Make::Cut => "cut",
    }
}
