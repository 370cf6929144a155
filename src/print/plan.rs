//! From the spec and its profiles to a print plan: layer heights and count, bead width,
//! temperatures, speeds, placement on the bed, and the curvature those layers program.
//!
//! The curvature is Timoshenko's bilayer formula ([`crate::theory::timoshenko`], the paper's
//! reference for both routes, Materials and Methods): the passive
//! first layer (thickness t_p, isotropic shrink strain e_p) and the active radial lines
//! (n x t_a, shrink e_a along the line) are both PLA, so the modulus ratio is 1 and the
//! mismatch is `de = e_p - e_a`. kappa(n) rises then falls with n (a thicker active part first
//! adds shrinkage, then only stiffness), so choosing n is a search, not an inversion.
//!
//! Every check that needs a profile lives here and names the spec key it is about.

use super::flow;
use super::sector::Sector;
use crate::error::{Error, Result};
use crate::geom::Point;
use crate::profile::{Material, Printer, ProfileSet};
use crate::spec::{PrintSettings, Spec};
use crate::theory::{Bilayer, Ply};

/// Range searched when `active_layers` is not given.
pub const AUTO_LAYERS: std::ops::RangeInclusive<u32> = 1..=12;

/// A printed kappa further than this (relative) from the target earns a warning.
const KAPPA_WARN: f64 = 0.10;

/// Allowed bead width, as multiples of the nozzle diameter.
const WIDTH_FACTOR_RANGE: (f64, f64) = (1.0, 2.0);

/// Everything the toolpath generators and the G-code emitter need.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The printer profile.
    pub printer: Printer,
    /// The filament profile.
    pub material: Material,
    /// Height of the Hilbert-filled first layer.
    pub passive_layer_mm: f64,
    /// Height of each radial layer.
    pub active_layer_mm: f64,
    /// Number of radial layers.
    pub active_layers: u32,
    /// True when `active_layers` was chosen from kappa.
    pub layers_from_kappa: bool,
    /// Nominal bead width (the Hilbert and radial generators adapt it locally).
    pub extrusion_width_mm: f64,
    /// Narrowest active bead: the printer's `min_extrusion_width_mm` (else 0.85 nozzle), or
    /// the nominal width if that is narrower.
    pub min_extrusion_width_mm: f64,
    /// Widest active bead: the printer's `max_extrusion_width_mm` (else 1.75 nozzle), or the
    /// nominal width if that is wider.
    pub max_extrusion_width_mm: f64,
    /// How far inside the ribbon's edge the active beads' rounded ends stop (the printer's
    /// `active_inset_mm`, else 0).
    pub active_inset_mm: f64,
    /// Nozzle temperature.
    pub nozzle_temp_c: f64,
    /// Bed temperature.
    pub bed_temp_c: f64,
    /// Print speed from the second layer on.
    pub print_speed_mm_s: f64,
    /// Print speed of the first layer.
    pub first_layer_speed_mm_s: f64,
    /// Isotropic shrink of the passive layer on actuation.
    pub passive_strain: f64,
    /// Shrink of the radial lines along the line on actuation.
    pub active_strain: f64,
    /// The spec's kappa.
    pub target_kappa_per_mm: f64,
    /// Where the ribbon's centre of curvature sits on the bed.
    pub centre_mm: Point,
}

/// The curvature (1/mm) a PLA bilayer programs: passive layer `passive_mm` with shrink
/// `passive_strain`, active layers of total thickness `active_mm` with shrink
/// `active_strain` along the lines; equal moduli (Timoshenko with n = 1).
pub fn bilayer_kappa_per_mm(
    passive_mm: f64,
    passive_strain: f64,
    active_mm: f64,
    active_strain: f64,
) -> f64 {
    let b = Bilayer {
        first: Ply {
            thickness_mm: passive_mm,
            young_mpa: 1.0,
        },
        second: Ply {
            thickness_mm: active_mm,
            young_mpa: 1.0,
        },
    };
    // The active side shrinks more, so the ribbon bends towards it: report |kappa|.
    b.curvature_per_mm(passive_strain - active_strain).abs()
}

/// The `n` in `range` whose kappa is closest to the target (the smaller `n` on a tie).
pub fn choose_active_layers(
    target_kappa_per_mm: f64,
    passive_mm: f64,
    passive_strain: f64,
    active_layer_mm: f64,
    active_strain: f64,
    range: std::ops::RangeInclusive<u32>,
) -> u32 {
    let miss = |n: u32| {
        (bilayer_kappa_per_mm(
            passive_mm,
            passive_strain,
            n as f64 * active_layer_mm,
            active_strain,
        ) - target_kappa_per_mm)
            .abs()
    };
    let lo = *range.start();
    range.fold(lo, |best, n| if miss(n) < miss(best) { n } else { best })
}

impl Plan {
    /// The curvature these layers program (what the solver's "print" route uses).
    pub fn kappa_per_mm(&self) -> f64 {
        bilayer_kappa_per_mm(
            self.passive_layer_mm,
            self.passive_strain,
            self.active_layers as f64 * self.active_layer_mm,
            self.active_strain,
        )
    }

    /// Total printed thickness.
    pub fn thickness_mm(&self) -> f64 {
        self.passive_layer_mm + self.active_layers as f64 * self.active_layer_mm
    }

    /// Flow spacing of the nominal bead at layer height `h`.
    pub fn spacing_mm(&self, height_mm: f64) -> f64 {
        flow::spacing_from_width_mm(self.extrusion_width_mm, height_mm)
    }

    /// Flow spacings of the narrowest and the widest active bead at layer height `h`.
    pub fn spacing_range_mm(&self, height_mm: f64) -> (f64, f64) {
        (
            flow::spacing_from_width_mm(self.min_extrusion_width_mm, height_mm),
            flow::spacing_from_width_mm(self.max_extrusion_width_mm, height_mm),
        )
    }
}

fn material_value(name: &str, key: &str, v: Option<f64>) -> Result<f64> {
    v.ok_or_else(|| Error::Profile {
        kind: "material".into(),
        name: name.into(),
        message: format!("`{key}` is needed to print with it"),
    })
}

fn at_most(key: &str, v: f64, max: f64, unit: &str, why: &str) -> Result<f64> {
    if v > max {
        return Err(Error::invalid(
            key,
            v,
            format!("at most {max}{unit} ({why})"),
        ));
    }
    Ok(v)
}

/// Make the plan for `spec`, loading its printer and material. Returns warnings beside it.
pub fn plan(spec: &Spec, profiles: &ProfileSet) -> Result<(Plan, Vec<String>)> {
    let p = spec.print.as_ref().ok_or_else(|| Error::Missing {
        key: "print".into(),
        hint: "add a [print] table (printer, material, passive_layer_mm, active_layer_mm)".into(),
    })?;
    let printer = profiles.printer(&p.printer)?;
    let material = filament(p, profiles)?;
    let mut warnings = Vec::new();
    check_layer_heights(p, &printer)?;
    let width = bead_width(p, &printer)?;
    let (nozzle_temp, bed_temp) = temperatures(p, &printer, &material)?;
    let (speed, first_speed) = speeds(p, &printer, &material)?;
    let (passive_strain, active_strain) = strains(p, &material)?;
    let (n, from_kappa) = layer_count(
        spec,
        p,
        &printer,
        passive_strain,
        active_strain,
        &mut warnings,
    )?;
    let centre = place(spec, p.centre_mm, &printer, width)?;
    let active_inset_mm = active_inset(&p.printer, &printer)?;
    let (min_w, max_w) = width_range(&p.printer, &printer)?;
    let plan = Plan {
        printer,
        material,
        passive_layer_mm: p.passive_layer_mm,
        active_layer_mm: p.active_layer_mm,
        active_layers: n,
        layers_from_kappa: from_kappa,
        extrusion_width_mm: width,
        min_extrusion_width_mm: min_w.min(width),
        max_extrusion_width_mm: max_w.max(width),
        active_inset_mm,
        nozzle_temp_c: nozzle_temp,
        bed_temp_c: bed_temp,
        print_speed_mm_s: speed,
        first_layer_speed_mm_s: first_speed,
        passive_strain,
        active_strain,
        target_kappa_per_mm: spec.ribbon.kappa_per_mm,
        centre_mm: centre,
    };
    Ok((plan, warnings))
}

/// The `[print]` material, which must be a filament.
fn filament(p: &PrintSettings, profiles: &ProfileSet) -> Result<Material> {
    let material = profiles.material(&p.material)?;
    if material.kind != "filament" {
        return Err(Error::invalid(
            "print.material",
            format!("{:?}", p.material),
            format!(
                "a filament (this profile is a {}: it is for `ribbonfab cut`)",
                material.kind
            ),
        ));
    }
    Ok(material)
}

fn check_layer_heights(p: &PrintSettings, printer: &Printer) -> Result<()> {
    for (key, h) in [
        ("print.passive_layer_mm", p.passive_layer_mm),
        ("print.active_layer_mm", p.active_layer_mm),
    ] {
        if h < printer.min_layer_height_mm || h > printer.max_layer_height_mm {
            return Err(Error::invalid(
                key,
                h,
                format!(
                    "the {} prints layers of [{}, {}] mm",
                    printer.name, printer.min_layer_height_mm, printer.max_layer_height_mm
                ),
            ));
        }
    }
    Ok(())
}

/// The printer's `active_inset_mm`: not negative (a bead past the first layer's edge hangs
/// over the bed), and less than a nozzle diameter (more only narrows the active layer).
fn active_inset(profile: &str, printer: &Printer) -> Result<f64> {
    let v = printer.active_inset_mm.unwrap_or(0.0);
    if !(0.0..printer.nozzle_diameter_mm).contains(&v) {
        return Err(Error::Profile {
            kind: "printer".into(),
            name: profile.into(),
            message: format!(
                "active_inset_mm = {v}: use 0 to {} mm (below the nozzle diameter)",
                printer.nozzle_diameter_mm
            ),
        });
    }
    Ok(v)
}

/// The printer's active bead width range. The widest must be at least twice the narrowest:
/// a line started between two others halves their gap, so the gap it splits is that wide.
fn width_range(profile: &str, printer: &Printer) -> Result<(f64, f64)> {
    let nozzle = printer.nozzle_diameter_mm;
    let lo = printer.min_extrusion_width_mm.unwrap_or(0.85 * nozzle);
    let hi = printer.max_extrusion_width_mm.unwrap_or(1.75 * nozzle);
    if !(lo > 0.0 && hi >= 2.0 * lo - 1e-9) {
        return Err(Error::Profile {
            kind: "printer".into(),
            name: profile.into(),
            message: format!(
                "min_extrusion_width_mm = {lo}, max_extrusion_width_mm = {hi}: the narrowest must be positive and the widest at least twice it (e.g. {} and {} mm for the {nozzle} mm nozzle)",
                0.85 * nozzle,
                1.75 * nozzle
            ),
        });
    }
    Ok((lo, hi))
}

/// The nominal bead width: the spec's, the printer's, or 1.125 nozzle diameters.
fn bead_width(p: &PrintSettings, printer: &Printer) -> Result<f64> {
    let nozzle = printer.nozzle_diameter_mm;
    let width = p
        .extrusion_width_mm
        .or(printer.extrusion_width_mm)
        .unwrap_or(1.125 * nozzle);
    let (wlo, whi) = (WIDTH_FACTOR_RANGE.0 * nozzle, WIDTH_FACTOR_RANGE.1 * nozzle);
    if width < wlo || width > whi {
        return Err(Error::invalid(
            "print.extrusion_width_mm",
            width,
            format!("[{wlo}, {whi}] mm for the {nozzle} mm nozzle"),
        ));
    }
    // The flow model needs a bead wider than its rounded sides.
    if p.passive_layer_mm >= width {
        return Err(Error::invalid(
            "print.passive_layer_mm",
            p.passive_layer_mm,
            format!("less than the extrusion width {width} mm"),
        ));
    }
    Ok(width)
}

/// Nozzle and bed temperatures, within the material's and the printer's limits.
fn temperatures(p: &PrintSettings, printer: &Printer, material: &Material) -> Result<(f64, f64)> {
    let mname = p.material.as_str();
    let max_nozzle = material
        .max_nozzle_temp_c
        .unwrap_or(f64::INFINITY)
        .min(printer.max_nozzle_temp_c);
    let nozzle_temp = at_most(
        "print.nozzle_temp_c",
        p.nozzle_temp_c.map_or_else(
            || material_value(mname, "nozzle_temp_c", material.nozzle_temp_c),
            Ok,
        )?,
        max_nozzle,
        " C",
        "the lower of the material's and the printer's limits",
    )?;
    if let Some(min) = printer.min_extrude_temp_c {
        if nozzle_temp < min {
            return Err(Error::invalid(
                "print.nozzle_temp_c",
                nozzle_temp,
                format!("at least {min} C: the firmware refuses to extrude colder"),
            ));
        }
    }
    let max_bed = material
        .max_bed_temp_c
        .unwrap_or(f64::INFINITY)
        .min(printer.max_bed_temp_c);
    let bed_temp = at_most(
        "print.bed_temp_c",
        p.bed_temp_c.map_or_else(
            || material_value(mname, "bed_temp_c", material.bed_temp_c),
            Ok,
        )?,
        max_bed,
        " C",
        "the lower of the material's and the printer's limits",
    )?;
    Ok((nozzle_temp, bed_temp))
}

/// Print and first-layer speeds, within the printer's feed-rate limits; the profile's own
/// travel, z and retraction speeds must respect them too.
fn speeds(p: &PrintSettings, printer: &Printer, material: &Material) -> Result<(f64, f64)> {
    let mname = p.material.as_str();
    let max_feed = printer
        .limits
        .max_feedrate_x_mm_s
        .min(printer.limits.max_feedrate_y_mm_s);
    let speed = at_most(
        "print.print_speed_mm_s",
        p.print_speed_mm_s.map_or_else(
            || material_value(mname, "print_speed_mm_s", material.print_speed_mm_s),
            Ok,
        )?,
        max_feed,
        " mm/s",
        "the printer's M203 X/Y feed-rate limit",
    )?;
    let first_speed = at_most(
        "print.first_layer_speed_mm_s",
        p.first_layer_speed_mm_s
            .or(material.first_layer_speed_mm_s)
            .unwrap_or(speed),
        max_feed,
        " mm/s",
        "the printer's M203 X/Y feed-rate limit",
    )?;
    if printer.travel_speed_mm_s > max_feed
        || printer.z_speed_mm_s > printer.limits.max_feedrate_z_mm_s
        || printer.retract_speed_mm_s > printer.limits.max_feedrate_e_mm_s
        || printer.deretract_speed_mm_s > printer.limits.max_feedrate_e_mm_s
    {
        return Err(Error::Profile {
            kind: "printer".into(),
            name: p.printer.clone(),
            message: "travel, z or retraction speed exceeds the profile's own M203 limits".into(),
        });
    }
    Ok((speed, first_speed))
}

/// The passive and active shrink strains; the active lines must shrink more.
fn strains(p: &PrintSettings, material: &Material) -> Result<(f64, f64)> {
    let mname = p.material.as_str();
    let passive_strain = match p.passive_strain {
        Some(v) => v,
        None => material_value(mname, "passive_strain", material.passive_strain)?,
    };
    let active_strain = match p.active_strain {
        Some(v) => v,
        None => material_value(mname, "active_strain", material.active_strain)?,
    };
    if active_strain >= passive_strain {
        return Err(Error::invalid(
            "print.active_strain",
            active_strain,
            format!(
                "below the passive strain {passive_strain}: the radial lines must shrink more than the first layer to curve the ribbon"
            ),
        ));
    }
    Ok((passive_strain, active_strain))
}

/// The number of active layers (given, or chosen from kappa) and whether it was chosen;
/// warns when the thickness or the printed kappa disagree with the spec.
fn layer_count(
    spec: &Spec,
    p: &PrintSettings,
    printer: &Printer,
    passive_strain: f64,
    active_strain: f64,
    warnings: &mut Vec<String>,
) -> Result<(u32, bool)> {
    let target = spec.ribbon.kappa_per_mm;
    let (n, from_kappa) = match p.active_layers {
        Some(n) => (n, false),
        None => (
            choose_active_layers(
                target,
                p.passive_layer_mm,
                passive_strain,
                p.active_layer_mm,
                active_strain,
                AUTO_LAYERS,
            ),
            true,
        ),
    };
    let thickness = p.passive_layer_mm + n as f64 * p.active_layer_mm;
    if thickness > printer.max_z_mm {
        return Err(Error::invalid(
            "print.active_layers",
            n,
            format!(
                "the part must stay under the printer's {} mm",
                printer.max_z_mm
            ),
        ));
    }
    if let (true, Some(t)) = (from_kappa, spec.ribbon.thickness_mm) {
        if (t - thickness).abs() > 1e-9 {
            warnings.push(format!(
                "ribbon.thickness_mm = {t} mm disagrees with the layers chosen from kappa ({} + {n} x {} = {thickness:.3} mm); the print uses {thickness:.3} mm",
                p.passive_layer_mm, p.active_layer_mm
            ));
        }
    }
    let printed_kappa = bilayer_kappa_per_mm(
        p.passive_layer_mm,
        passive_strain,
        thickness - p.passive_layer_mm,
        active_strain,
    );
    let miss = (printed_kappa - target) / target;
    if miss.abs() > KAPPA_WARN {
        let how = if from_kappa {
            format!(
                "no active_layers in {}..={} comes closer",
                AUTO_LAYERS.start(),
                AUTO_LAYERS.end()
            )
        } else {
            "omit print.active_layers to choose the closest count".into()
        };
        warnings.push(format!(
            "the layers give kappa = {printed_kappa:.4} 1/mm, {:+.0}% off the target ribbon.kappa_per_mm = {target}; {how} (or change print.active_strain / the layer heights)",
            100.0 * miss
        ));
    }
    Ok((n, from_kappa))
}

/// Where the centre of curvature goes: the spec's `centre_mm`, or the point that centres the
/// ribbon's footprint on the bed. Either way the footprint plus a bead width must fit.
fn place(spec: &Spec, centre: Option<[f64; 2]>, printer: &Printer, width_mm: f64) -> Result<Point> {
    let b = Sector::of(&spec.ribbon).bounds_mm();
    // Beads reach a little past the ribbon's edge; keep a full bead width of margin.
    let m = width_mm;
    let (bx, by) = (printer.bed_x_mm, printer.bed_y_mm);
    let (sx, sy) = (b[2] - b[0] + 2.0 * m, b[3] - b[1] + 2.0 * m);
    if sx > bx || sy > by {
        return Err(Error::invalid(
            "ribbon.mid_radius_mm",
            spec.ribbon.mid_radius_mm,
            format!(
                "this ribbon's footprint is {sx:.1} x {sy:.1} mm; the {}'s bed is {bx} x {by} mm",
                printer.name
            ),
        ));
    }
    let (xlo, xhi) = (m - b[0], bx - m - b[2]);
    let (ylo, yhi) = (m - b[1], by - m - b[3]);
    match centre {
        None => Ok(Point::new(0.5 * (xlo + xhi), 0.5 * (ylo + yhi))),
        Some(c) => {
            if c[0] < xlo || c[0] > xhi || c[1] < ylo || c[1] > yhi {
                return Err(Error::invalid(
                    "print.centre_mm",
                    format!("[{}, {}]", c[0], c[1]),
                    format!(
                        "x in [{xlo:.2}, {xhi:.2}] and y in [{ylo:.2}, {yhi:.2}] mm, so that the ribbon stays on the {bx} x {by} mm bed"
                    ),
                ));
            }
            Ok(Point::new(c[0], c[1]))
        }
    }
}
