//! The coupon bed: how many strips, where they go, the plan they print with, and the
//! measuring table (CSV) the user fills in after the bath.

use crate::error::{Error, Result};
use crate::geom::Point;
use crate::print::coupon::{self, Coupon};
use crate::print::{self, gcode, Plan};
use crate::profile::ProfileSet;
use crate::spec::Spec;

/// Gap between two coupons' teeth and the next coupon's body.
const GAP_MM: f64 = 5.0;
/// Space the teeth take above a coupon's body (three rows of the passive grid, rounded up).
const TEETH_MM: f64 = 2.0;

/// What `ribbonfab calibrate print` makes.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// Printer profile.
    pub printer: String,
    /// Filament profile.
    pub material: String,
    /// The ribbon's passive (first) layer height.
    pub passive_layer_mm: f64,
    /// Height of each active layer.
    pub active_layer_mm: f64,
    /// Coupons are printed with 1..=max_layers active layers.
    pub max_layers: u32,
    /// Coupons per layer count.
    pub copies: u32,
    /// Strip length (along the active lines).
    pub length_mm: f64,
    /// Strip width.
    pub width_mm: f64,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            printer: "prusa-mk3s".into(),
            material: "pla".into(),
            passive_layer_mm: 0.15,
            active_layer_mm: 0.05,
            max_layers: 6,
            copies: 2,
            length_mm: 40.0,
            width_mm: 5.0,
        }
    }
}

/// The coupon bed, emitted.
#[derive(Debug, Clone)]
pub struct CouponPrint {
    /// The plan every coupon prints with (its `active_layers` is the tallest coupon's).
    pub plan: Plan,
    /// The strips, coupon 1 first.
    pub coupons: Vec<Coupon>,
    /// The G-code and its totals.
    pub gcode: gcode::Output,
}

/// The plan: the same checks and settings as a ribbon printed with these layers. A stand-in
/// ribbon carries the `[print]` table through [`print::plan`]; its kappa is the tallest
/// coupon's, so the file's header states the curvature of that coupon.
fn coupon_plan(o: &Options, profiles: &ProfileSet) -> Result<Plan> {
    let text = format!(
        "name = \"coupons\"\n[ribbon]\nmid_radius_mm = 40.0\nwidth_mm = {w}\nopening_deg = 30.0\nkappa_per_mm = 0.1\n\
         [print]\nprinter = {p:?}\nmaterial = {m:?}\npassive_layer_mm = {h0}\nactive_layer_mm = {ha}\nactive_layers = {n}\n",
        w = o.width_mm,
        p = o.printer,
        m = o.material,
        h0 = o.passive_layer_mm,
        ha = o.active_layer_mm,
        n = o.max_layers,
    );
    let spec = Spec::parse(&text)?;
    let (mut plan, _) = print::plan(&spec, profiles)?;
    plan.target_kappa_per_mm = plan.kappa_per_mm();
    Ok(plan)
}

fn check(o: &Options) -> Result<()> {
    if !(1..=12).contains(&o.max_layers) {
        return Err(Error::invalid("--layers", o.max_layers, "1 to 12"));
    }
    if !(1..=4).contains(&o.copies) {
        return Err(Error::invalid("--copies", o.copies, "1 to 4"));
    }
    if !(10.0..=120.0).contains(&o.length_mm) {
        return Err(Error::invalid("--length-mm", o.length_mm, "10 to 120 mm"));
    }
    if !(2.0..=20.0).contains(&o.width_mm) {
        return Err(Error::invalid("--width-mm", o.width_mm, "2 to 20 mm"));
    }
    Ok(())
}

/// The strips, stacked along y and centred on the bed; coupon k has
/// `(k - 1) % max_layers + 1` active layers.
pub fn layout(o: &Options, plan: &Plan) -> Result<Vec<Coupon>> {
    let p = &plan.printer;
    let n = o.max_layers * o.copies;
    let pitch = o.width_mm + TEETH_MM + GAP_MM;
    let height = n as f64 * pitch - GAP_MM;
    let margin = plan.extrusion_width_mm;
    let s0 = plan.spacing_mm(plan.passive_layer_mm);
    let probe = Coupon {
        id: n,
        active_layers: 1,
        origin_mm: Point::new(0.0, 0.0),
        length_mm: o.length_mm,
        width_mm: o.width_mm,
    };
    let g = probe.grid(s0);
    if coupon::teeth_cols(n) > g.cols {
        let need = coupon::teeth_cols(n) as f64 * g.sx_mm;
        return Err(Error::invalid(
            "--length-mm",
            o.length_mm,
            format!(
                "at least {need:.0} mm, to carry the {n} teeth of coupon {n} (or fewer --copies)"
            ),
        ));
    }
    if height + 2.0 * margin > p.bed_y_mm - p.travel_min_y_mm.max(0.0)
        || o.length_mm + 2.0 * margin > p.bed_x_mm
    {
        return Err(Error::invalid(
            "--copies",
            o.copies,
            format!(
                "fewer: {n} coupons take {:.0} x {height:.0} mm, the {}'s bed is {} x {} mm",
                o.length_mm, p.name, p.bed_x_mm, p.bed_y_mm
            ),
        ));
    }
    let x0 = 0.5 * (p.bed_x_mm - o.length_mm);
    let y0 = 0.5 * (p.bed_y_mm - height);
    Ok((0..n)
        .map(|k| Coupon {
            id: k + 1,
            active_layers: k % o.max_layers + 1,
            origin_mm: Point::new(x0, y0 + k as f64 * pitch),
            length_mm: o.length_mm,
            width_mm: o.width_mm,
        })
        .collect())
}

/// Plan, lay out and emit the coupon bed.
pub fn generate(o: &Options, profiles: &ProfileSet) -> Result<CouponPrint> {
    check(o)?;
    let plan = coupon_plan(o, profiles)?;
    let coupons = layout(o, &plan)?;
    let part = coupon::coupons_part(&coupons, &plan);
    let mut out = gcode::emit(std::slice::from_ref(&part), &plan)?;
    // Say in the header what the file is: the emitter's own first line names a ribbon.
    let note = format!(
        "; calibration coupons: {} strips {} x {} mm, coupon k has k teeth and (k - 1) % {} + 1 active layers along the strip\n",
        coupons.len(),
        gcode::num(o.length_mm, 3),
        gcode::num(o.width_mm, 3),
        o.max_layers
    );
    let at = out.text.find('\n').map_or(0, |i| i + 1);
    out.text.insert_str(at, &note);
    Ok(CouponPrint {
        plan,
        coupons,
        gcode: out,
    })
}

/// Timoshenko's curvature of coupon `c` under `plan`'s nominal strains.
pub fn nominal_kappa_per_mm(c: &Coupon, plan: &Plan) -> f64 {
    print::plan::bilayer_kappa_per_mm(
        plan.passive_layer_mm,
        plan.passive_strain,
        c.active_layers as f64 * plan.active_layer_mm,
        plan.active_strain,
    )
}

/// The measuring table to fill in: one row per coupon with its printed geometry, the
/// nominal concave radius for orientation, and empty measurement columns ([`super::fit`] reads it).
pub fn measuring_csv(cp: &CouponPrint) -> String {
    let plan = &cp.plan;
    let mut out = String::from(
        "# ribbonfab calibration coupons: fill in radius_mm (or chord_mm and sagitta_mm) and, if you can, length_after_mm; leave a cell empty when not measured\n",
    );
    out.push_str(&format!(
        "# material = {}, printer = {}; nominal strains {} passive / {} active\n",
        plan.material.name, plan.printer.name, plan.passive_strain, plan.active_strain
    ));
    out.push_str(super::fit::HEADER);
    out.push('\n');
    for c in &cp.coupons {
        let k = nominal_kappa_per_mm(c, plan);
        let h = plan.passive_layer_mm + c.active_layers as f64 * plan.active_layer_mm;
        out.push_str(&format!(
            "{},{},{},{},{},,,,,{}\n",
            c.id,
            c.active_layers,
            gcode::num(plan.passive_layer_mm, 4),
            gcode::num(plan.active_layer_mm, 4),
            gcode::num(c.length_mm, 3),
            gcode::num(1.0 / k - 0.5 * h, 1),
        ));
    }
    out
}
