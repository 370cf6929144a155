//! The MK3S dialect, written the way PrusaSlicer writes it so that its G-code viewer reads the
//! layers (`;LAYER_CHANGE`, `;Z:`, `;HEIGHT:`) and path roles (`;TYPE:`, `;WIDTH:`): absolute
//! XYZ, relative E (M83), the printer's start and end templates, `M73` progress and a footer
//! with the filament used and the estimated time.
//!
//! Several placed parts print together, layer by layer, in one file ([`emit`] takes a slice).
//! Between strokes the nozzle travels; it retracts and lifts only when the travel is longer
//! than the printer's `retract_before_travel_mm`.

use super::firmware::{self, Progress};
use super::flow;
use super::parse;
use super::path::{Layer, PlacedPart};
use super::plan::Plan;
use super::sector::Sector;
use crate::error::{Error, Result};
use crate::geom::Point;
use crate::profile::Printer;

/// What a G-code file holds, beside its text.
#[derive(Debug, Clone, PartialEq)]
pub struct Stats {
    /// Filament fed, start and end templates included.
    pub filament_mm: f64,
    /// Its mass.
    pub filament_g: f64,
    /// Estimated printing time (heating waits not counted).
    pub time_s: f64,
    /// Retractions in place: before each long travel, and at the end unless the printer
    /// wipes (a wipe retracts while it moves).
    pub retractions: usize,
    /// `;LAYER_CHANGE` layers.
    pub layers: usize,
}

/// The emitted file.
#[derive(Debug, Clone, PartialEq)]
pub struct Output {
    /// The G-code.
    pub text: String,
    /// What it holds.
    pub stats: Stats,
}

/// `v` rounded to `decimals` places, as an integer count of 10^-decimals.
fn fixed(v: f64, decimals: usize) -> i64 {
    (v * 10f64.powi(decimals as i32)).round() as i64
}

/// Fixed-point number with trailing zeros trimmed ("0.15", "12", never "-0"). Integer
/// formatting: exact, deterministic, and much cheaper than float formatting.
pub fn num(v: f64, decimals: usize) -> String {
    let mut s = String::with_capacity(12);
    push_num(&mut s, v, decimals);
    s
}

/// [`num`] appended to `out` without allocating (the emitter writes tens of thousands).
fn push_num(out: &mut String, v: f64, decimals: usize) {
    let n = fixed(v, decimals);
    if n < 0 {
        out.push('-');
    }
    let mut m = n.unsigned_abs();
    // Digits from the right, then the fraction's trailing zeros dropped.
    let mut buf = [0u8; 24];
    let mut len = 0;
    let mut frac_digits = decimals;
    while frac_digits > 0 && m.is_multiple_of(10) {
        m /= 10;
        frac_digits -= 1;
    }
    let mut written = 0;
    loop {
        buf[len] = b'0' + (m % 10) as u8;
        len += 1;
        m /= 10;
        written += 1;
        if written == frac_digits {
            buf[len] = b'.';
            len += 1;
        }
        if m == 0 && written > frac_digits {
            break;
        }
    }
    out.extend(buf[..len].iter().rev().map(|&b| b as char));
}

/// One body line, with the motion it makes for the time estimate.
enum Item {
    Text(String),
    Motion { text: String, m: Motion },
    Progress,
}

#[derive(Clone, Copy)]
struct Motion {
    from: [f64; 3],
    to: [f64; 3],
    e_mm: f64,
    feed_mm_s: f64,
    accel_mm_s2: f64,
}

struct Writer<'a> {
    printer: &'a Printer,
    items: Vec<Item>,
    pos: [f64; 3],
    feed_mm_s: f64,
    filament_mm: f64,
    retractions: usize,
    print_accel: f64,
    travel_accel: f64,
    /// Fan percentage in force.
    fan: u32,
    /// Flow percentage in force (none written yet).
    flow: Option<f64>,
}

impl Writer<'_> {
    /// Where the nozzle is, in the bed plane.
    fn xy(&self) -> Point {
        Point::new(self.pos[0], self.pos[1])
    }

    fn text(&mut self, s: impl Into<String>) {
        self.items.push(Item::Text(s.into()));
    }

    fn motion(&mut self, to: [f64; 3], e_mm: f64, feed_mm_s: f64, accel: f64) {
        let mut s = String::with_capacity(40);
        s.push_str("G1");
        for (k, a) in [" X", " Y", " Z"].iter().enumerate() {
            if fixed(to[k], 3) != fixed(self.pos[k], 3) {
                s.push_str(a);
                push_num(&mut s, to[k], 3);
            }
        }
        if e_mm != 0.0 {
            s.push_str(" E");
            push_num(&mut s, e_mm, 5);
        }
        if (feed_mm_s - self.feed_mm_s).abs() > 1e-9 {
            s.push_str(" F");
            push_num(&mut s, feed_mm_s * 60.0, 0);
            self.feed_mm_s = feed_mm_s;
        }
        let m = Motion {
            from: self.pos,
            to,
            e_mm,
            feed_mm_s,
            accel_mm_s2: accel,
        };
        self.filament_mm += e_mm;
        self.pos = to;
        self.items.push(Item::Motion { text: s, m });
    }

    /// Pull `length_mm` of filament back without moving.
    fn retract_in_place(&mut self, length_mm: f64) {
        self.retractions += 1;
        let (v, a) = (self.printer.retract_speed_mm_s, self.travel_accel);
        self.motion(self.pos, -length_mm, v, a);
    }

    /// The retraction after the last bead: while moving back along `path` (the last
    /// stroke, bed frame, ending where the nozzle is) when the printer wipes, as PrusaSlicer
    /// wipes: at 0.8 x the travel speed, for as long as the retraction takes at its own speed.
    fn final_retraction(&mut self, path: &[Point]) {
        let p = self.printer;
        let length = p.retract_length_mm;
        if length <= 0.0 {
            return;
        }
        let mut left = length;
        if p.wipe.unwrap_or(false) {
            let speed = 0.8 * p.travel_speed_mm_s;
            let dist = length / p.retract_speed_mm_s * speed;
            let mut walked = 0.0;
            self.text(";WIPE_START");
            for q in path.iter().rev().skip(1) {
                if walked >= dist - 1e-9 || left <= 1e-9 {
                    break;
                }
                let here = self.xy();
                let seg = here.dist_mm(q);
                if seg <= 0.0 {
                    continue;
                }
                let step = seg.min(dist - walked);
                let t = step / seg;
                let to = Point::new(
                    here.x_mm + t * (q.x_mm - here.x_mm),
                    here.y_mm + t * (q.y_mm - here.y_mm),
                );
                let e = (length * step / dist).min(left);
                let a = self.travel_accel;
                self.motion([to.x_mm, to.y_mm, self.pos[2]], -e, speed, a);
                walked += step;
                left -= e;
            }
            self.text(";WIPE_END");
        }
        if left > 1e-9 {
            self.retract_in_place(left);
        }
    }

    /// Travel to `xy` at height `z`, retracting and lifting when the travel is long and
    /// (if the printer allows) leaves the part's `footprint` (bed frame via `offset`).
    fn travel(&mut self, xy: Point, z: f64, footprint: Option<(&Sector, Point)>) {
        let p = self.printer;
        let from = self.xy();
        let len = from.dist_mm(&xy);
        let over_part = p.only_retract_when_crossing_edges.unwrap_or(false)
            && footprint.is_some_and(|(s, off)| {
                let k = (len / 0.1).ceil().max(1.0) as usize;
                (0..=k).all(|i| {
                    let t = i as f64 / k as f64;
                    let q = Point::new(
                        from.x_mm + t * (xy.x_mm - from.x_mm) - off.x_mm,
                        from.y_mm + t * (xy.y_mm - from.y_mm) - off.y_mm,
                    );
                    s.outside_distance_mm(q) <= 1e-6
                })
            });
        let far = len > p.retract_before_travel_mm && !over_part;
        if far {
            let a = self.travel_accel;
            self.retract_in_place(p.retract_length_mm);
            let lift = [self.pos[0], self.pos[1], self.pos[2].max(z) + p.z_hop_mm];
            self.motion(lift, 0.0, p.z_speed_mm_s, a);
            self.motion([xy.x_mm, xy.y_mm, lift[2]], 0.0, p.travel_speed_mm_s, a);
            self.motion([xy.x_mm, xy.y_mm, z], 0.0, p.z_speed_mm_s, a);
            self.motion(self.pos, p.retract_length_mm, p.deretract_speed_mm_s, a);
        } else {
            if (self.pos[2] - z).abs() > 1e-12 {
                self.motion(
                    [self.pos[0], self.pos[1], z],
                    0.0,
                    p.z_speed_mm_s,
                    self.travel_accel,
                );
            }
            if self.xy().dist_mm(&xy) > 0.0 {
                self.motion(
                    [xy.x_mm, xy.y_mm, z],
                    0.0,
                    p.travel_speed_mm_s,
                    self.travel_accel,
                );
            }
        }
    }
}

/// Fill `{name}` placeholders of a template; an unknown name is a profile error.
fn fill(template: &str, values: &[(&str, String)], printer: &str) -> Result<String> {
    let mut out = String::new();
    let mut rest = template;
    while let Some(a) = rest.find('{') {
        out.push_str(&rest[..a]);
        let b = rest[a..].find('}').ok_or_else(|| Error::Profile {
            kind: "printer".into(),
            name: printer.into(),
            message: "unclosed `{` in a G-code template".into(),
        })? + a;
        let key = &rest[a + 1..b];
        let v = values
            .iter()
            .find(|(k, _)| *k == key)
            .ok_or_else(|| Error::Profile {
                kind: "printer".into(),
                name: printer.into(),
                message: format!(
                    "unknown placeholder `{{{key}}}` in a G-code template; known: {}",
                    values
                        .iter()
                        .map(|(k, _)| *k)
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            })?;
        out.push_str(&v.1);
        rest = &rest[b + 1..];
    }
    out.push_str(rest);
    Ok(out.trim().to_string())
}

fn limits_block(p: &Printer) -> String {
    let l = &p.limits;
    let mut out = format!(
        "M201 X{} Y{} Z{} E{} ; sets maximum accelerations, mm/sec^2\n",
        num(l.max_acceleration_x_mm_s2, 0),
        num(l.max_acceleration_y_mm_s2, 0),
        num(l.max_acceleration_z_mm_s2, 0),
        num(l.max_acceleration_e_mm_s2, 0),
    );
    if p.write_max_feedrates.unwrap_or(true) {
        out.push_str(&format!(
            "M203 X{} Y{} Z{} E{} ; sets maximum feedrates, mm/sec\n",
            num(l.max_feedrate_x_mm_s, 0),
            num(l.max_feedrate_y_mm_s, 0),
            num(l.max_feedrate_z_mm_s, 0),
            num(l.max_feedrate_e_mm_s, 0),
        ));
    }
    out.push_str(&format!(
        "M204 P{} R{} T{} ; sets acceleration (P, T) and retract acceleration (R), mm/sec^2\n\
         M205 X{} Y{} Z{} E{} ; sets the jerk limits, mm/sec\n\
         M205 S0 T0 ; sets the minimum extruding and travel feed rate, mm/sec",
        num(l.acceleration_print_mm_s2, 0),
        num(l.acceleration_retract_mm_s2, 0),
        num(l.acceleration_travel_mm_s2, 0),
        num(l.jerk_x_mm_s, 2),
        num(l.jerk_y_mm_s, 2),
        num(l.jerk_z_mm_s, 2),
        num(l.jerk_e_mm_s, 2),
    ));
    out
}

/// "1h 2m 3s" as PrusaSlicer prints times.
pub fn duration(s: f64) -> String {
    let t = s.round() as u64;
    let (h, m, sec) = (t / 3600, (t / 60) % 60, t % 60);
    if h > 0 {
        format!("{h}h {m}m {sec}s")
    } else if m > 0 {
        format!("{m}m {sec}s")
    } else {
        format!("{sec}s")
    }
}

/// Time of each motion: a trapezoidal speed profile per move, with junction speeds limited by
/// the jerk (a corner of angle phi is taken at jerk / (2 sin(phi / 2))) and by what the
/// neighbouring moves can accelerate to — the planner Marlin-style firmware runs.
fn motion_times(ms: &[Motion], jerk_mm_s: f64) -> Vec<f64> {
    let n = ms.len();
    let dir = |m: &Motion| {
        let d = [
            m.to[0] - m.from[0],
            m.to[1] - m.from[1],
            m.to[2] - m.from[2],
        ];
        let l = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        (
            l,
            if l > 0.0 {
                [d[0] / l, d[1] / l, d[2] / l]
            } else {
                [0.0; 3]
            },
        )
    };
    let geo: Vec<(f64, [f64; 3])> = ms.iter().map(dir).collect();
    // Speed at the junction before move i (0 before a pure-E move or the first move).
    let mut vj = vec![0.0f64; n + 1];
    for i in 1..n {
        let ((la, da), (lb, db)) = (geo[i - 1], geo[i]);
        if la == 0.0 || lb == 0.0 {
            continue;
        }
        let cos = (da[0] * db[0] + da[1] * db[1] + da[2] * db[2]).clamp(-1.0, 1.0);
        let half_sin = ((1.0 - cos) * 0.5).sqrt();
        let corner = if half_sin < 1e-9 {
            f64::INFINITY
        } else {
            jerk_mm_s / (2.0 * half_sin)
        };
        vj[i] = ms[i - 1].feed_mm_s.min(ms[i].feed_mm_s).min(corner);
    }
    for i in (0..n).rev() {
        let reach = (vj[i + 1].powi(2) + 2.0 * ms[i].accel_mm_s2 * geo[i].0).sqrt();
        vj[i] = vj[i].min(reach);
    }
    for i in 0..n {
        let reach = (vj[i].powi(2) + 2.0 * ms[i].accel_mm_s2 * geo[i].0).sqrt();
        vj[i + 1] = vj[i + 1].min(reach);
    }
    (0..n)
        .map(|i| {
            let m = &ms[i];
            let l = geo[i].0;
            if l == 0.0 {
                return if m.feed_mm_s > 0.0 {
                    m.e_mm.abs() / m.feed_mm_s
                } else {
                    0.0
                };
            }
            let (v0, v1, vm, a) = (vj[i], vj[i + 1], m.feed_mm_s, m.accel_mm_s2);
            let d1 = (vm * vm - v0 * v0) / (2.0 * a);
            let d2 = (vm * vm - v1 * v1) / (2.0 * a);
            if d1 + d2 <= l {
                (vm - v0) / a + (vm - v1) / a + (l - d1 - d2) / vm
            } else {
                let vp = ((2.0 * a * l + v0 * v0 + v1 * v1) * 0.5).sqrt();
                (vp - v0) / a + (vp - v1) / a
            }
        })
        .collect()
}

/// Every printed point must be on the bed.
fn check_on_bed(parts: &[PlacedPart], p: &Printer) -> Result<()> {
    for q in parts {
        for l in &q.layers {
            for s in &l.strokes {
                for pt in &s.points {
                    let on_bed = pt.plus(q.offset_mm);
                    let (x, y) = (on_bed.x_mm, on_bed.y_mm);
                    if !(0.0..=p.bed_x_mm).contains(&x) || !(0.0..=p.bed_y_mm).contains(&y) {
                        return Err(Error::invalid(
                            "print.centre_mm",
                            format!("[{}, {}]", q.offset_mm.x_mm, q.offset_mm.y_mm),
                            format!(
                                "part `{}` reaches ({x:.2}, {y:.2}), off the {} x {} mm bed",
                                q.name, p.bed_x_mm, p.bed_y_mm
                            ),
                        ));
                    }
                }
            }
        }
    }
    Ok(())
}

/// The first layer's bead centre lines on the bed: [x_min, y_min, x_max, y_max], for a
/// printer that probes only the area it prints (`M555`).
fn first_layer_box(parts: &[PlacedPart]) -> [f64; 4] {
    let mut b = [
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    ];
    for q in parts {
        let pts = q.layers.first().into_iter().flat_map(|l| &l.strokes);
        for pt in pts.flat_map(|s| &s.points) {
            let p = pt.plus(q.offset_mm);
            b = [
                b[0].min(p.x_mm),
                b[1].min(p.y_mm),
                b[2].max(p.x_mm),
                b[3].max(p.y_mm),
            ];
        }
    }
    if b[0] > b[2] {
        return [0.0; 4];
    }
    b
}

/// The printer's start and end templates filled for this plan, and read back (the start
/// leaves the nozzle somewhere and both extrude: the purge line, the final retraction).
struct Templates {
    start: String,
    end: String,
    start_parsed: parse::Gcode,
    end_parsed: parse::Gcode,
}

impl Templates {
    fn fill(parts: &[PlacedPart], plan: &Plan) -> Result<Templates> {
        let p = &plan.printer;
        let lift_z = (plan.thickness_mm() + 10.0).min(p.max_z_mm);
        let b = first_layer_box(parts);
        let values: Vec<(&str, String)> = vec![
            ("first_layer_x_mm", num(b[0], 2)),
            ("first_layer_y_mm", num(b[1], 2)),
            ("first_layer_w_mm", num(b[2] - b[0], 2)),
            ("first_layer_h_mm", num(b[3] - b[1], 2)),
            ("model", p.model.clone()),
            ("nozzle_diameter_mm", num(p.nozzle_diameter_mm, 3)),
            ("firmware", p.firmware.clone()),
            ("limits", limits_block(p)),
            (
                "travel_acceleration_mm_s2",
                num(p.limits.acceleration_travel_mm_s2, 0),
            ),
            ("bed_temp_c", num(plan.bed_temp_c, 0)),
            ("nozzle_temp_c", num(plan.nozzle_temp_c, 0)),
            ("lift_z_mm", num(lift_z, 3)),
            (
                "first_layer_z_mm",
                num(parts[0].layers.first().map_or(0.2, |l| l.z_mm), 3),
            ),
            ("park_x_mm", num(p.park_x_mm, 3)),
            ("park_y_mm", num(p.park_y_mm, 3)),
        ];
        let start = fill(&p.start_gcode, &values, &p.name)?;
        let end = fill(&p.end_gcode, &values, &p.name)?;
        let read = |which: &str, text: &str| {
            parse::parse(text).map_err(|m| Error::Profile {
                kind: "printer".into(),
                name: p.name.clone(),
                message: format!("{which}: {m}"),
            })
        };
        let start_parsed = read("start_gcode", &start)?;
        let end_parsed = read("end_gcode", &end)?;
        Ok(Templates {
            start,
            end,
            start_parsed,
            end_parsed,
        })
    }

    /// Time of the templates' own moves, at their feed rates.
    fn time_s(&self) -> f64 {
        self.start_parsed
            .moves
            .iter()
            .chain(self.end_parsed.moves.iter())
            .map(|m| {
                let d = (m.xy_length_mm().powi(2) + (m.to[2] - m.from[2]).powi(2)).sqrt();
                let v = m.feed_mm_s.max(1.0);
                if d > 0.0 {
                    d / v
                } else {
                    m.e_mm.abs() / v
                }
            })
            .sum()
    }

    /// Filament the templates extrude.
    fn filament_mm(&self) -> f64 {
        self.start_parsed.moves.iter().map(|m| m.e_mm).sum::<f64>()
            + self.end_parsed.moves.iter().map(|m| m.e_mm).sum::<f64>()
    }
}

/// Layer `li` of every part, at the layer's own speed; the comments PrusaSlicer's viewer reads
/// come first, then each part's strokes joined by travels.
fn write_layer(w: &mut Writer, parts: &[PlacedPart], plan: &Plan, li: usize) -> Result<()> {
    let p = &plan.printer;
    let (z, h, role) = {
        let l0 = &parts[0].layers[li];
        (l0.z_mm, l0.height_mm, l0.role)
    };
    w.text(";LAYER_CHANGE");
    w.text(format!(";Z:{}", num(z, 3)));
    w.text(format!(";HEIGHT:{}", num(h, 3)));
    w.items.push(Item::Progress);
    layer_settings(w, plan, li, h);
    let speed = if li == 0 {
        plan.first_layer_speed_mm_s
    } else {
        plan.print_speed_mm_s
    };
    for q in parts {
        let layer = &q.layers[li];
        if (layer.z_mm - z).abs() > 1e-9 || layer.role != role {
            return Err(Error::invalid(
                "parts",
                &q.name,
                "every part must have the same layer heights and roles",
            ));
        }
        write_strokes(w, q, layer, speed, p.filament_diameter_mm);
    }
    Ok(())
}

/// The layer's fan, flow and print acceleration, each written when it changes.
fn layer_settings(w: &mut Writer, plan: &Plan, li: usize, height_mm: f64) {
    let p = &plan.printer;
    let fan = firmware::fan_percent(&plan.material, li);
    if fan != w.fan {
        w.text(firmware::fan_line(fan));
        w.fan = fan;
    }
    let flow = firmware::flow_percent(p, height_mm);
    if w.flow != Some(flow) {
        w.text(format!(
            "M221 S{} ; flow for {} mm layers",
            num(flow, 1),
            num(height_mm, 3)
        ));
        w.flow = Some(flow);
    }
    let l = &p.limits;
    let max_a = l.max_acceleration_x_mm_s2.min(l.max_acceleration_y_mm_s2);
    let accel = firmware::print_acceleration(p, li);
    let set = accel.min(max_a);
    if p.first_layer_acceleration_mm_s2.is_some() && (set != w.print_accel || li == 0) {
        w.text(format!("M204 P{} ; print acceleration", num(accel, 0)));
    }
    w.print_accel = set;
}

/// One part's strokes of one layer, placed at the part's offset.
fn write_strokes(w: &mut Writer, q: &PlacedPart, layer: &Layer, speed: f64, filament_mm: f64) {
    let (z, h) = (layer.z_mm, layer.height_mm);
    let off = q.offset_mm;
    let mut typed = false;
    let mut width_shown = String::new();
    for s in &layer.strokes {
        let at = |k: usize| s.points[k].plus(off);
        w.travel(at(0), z, q.footprint.as_ref().map(|s| (s, off)));
        if !typed {
            w.text(format!(";TYPE:{}", layer.role.gcode_type()));
            typed = true;
        }
        for k in 0..s.spacings_mm.len() {
            let width = flow::width_from_spacing_mm(s.spacings_mm[k], h);
            let ws = num(width, 3);
            if ws != width_shown {
                w.text(format!(";WIDTH:{ws}"));
                width_shown = ws;
            }
            let b = at(k + 1);
            let len = w.xy().dist_mm(&b);
            let e = flow::e_mm(len, width, h, filament_mm);
            let a = w.print_accel;
            w.motion([b.x_mm, b.y_mm, z], e, speed, a);
        }
    }
}

/// Write the G-code that prints `parts` with `plan`. All parts must share the plan's layers.
pub fn emit(parts: &[PlacedPart], plan: &Plan) -> Result<Output> {
    let p = &plan.printer;
    let n_layers = parts.first().map_or(0, |q| q.layers.len());
    if parts.is_empty() || parts.iter().any(|q| q.layers.len() != n_layers) {
        return Err(Error::invalid(
            "parts",
            parts.len(),
            "one or more parts, all with the same layers",
        ));
    }
    check_on_bed(parts, p)?;
    let t = Templates::fill(parts, plan)?;
    let l = &p.limits;
    let max_a = l.max_acceleration_x_mm_s2.min(l.max_acceleration_y_mm_s2);
    let mut w = Writer {
        printer: p,
        items: Vec::new(),
        pos: t.start_parsed.end_position().unwrap_or([0.0; 3]),
        feed_mm_s: 0.0,
        filament_mm: 0.0,
        retractions: 0,
        print_accel: l.acceleration_print_mm_s2.min(max_a),
        travel_accel: l.acceleration_travel_mm_s2.min(max_a),
        fan: 0,
        flow: None,
    };
    for line in firmware::start_lines(p, &plan.material) {
        w.text(line);
    }
    w.text("M107 ; fan off for the first layer");
    for li in 0..n_layers {
        write_layer(&mut w, parts, plan, li)?;
    }
    let last = parts.iter().rev().find_map(|q| {
        let s = q.layers.last()?.strokes.last()?;
        Some(
            s.points
                .iter()
                .map(|pt| pt.plus(q.offset_mm))
                .collect::<Vec<_>>(),
        )
    });
    w.final_retraction(last.as_deref().unwrap_or(&[]));
    for line in firmware::end_lines(p) {
        w.text(line);
    }
    Ok(finish(&w, &t, plan, n_layers))
}

/// The file around the body: header, start template, the body with `M73` progress, end
/// template and the footer of totals.
fn finish(w: &Writer, t: &Templates, plan: &Plan, n_layers: usize) -> Output {
    let p = &plan.printer;
    let l = &p.limits;
    // Times: the start template's moves count too (heating waits are not estimated).
    let motions: Vec<Motion> = w
        .items
        .iter()
        .filter_map(|it| match it {
            Item::Motion { m, .. } => Some(*m),
            _ => None,
        })
        .collect();
    let times = mode_times(&motions, l);
    let silent_times = p.silent_limits.as_ref().map(|sl| mode_times(&motions, sl));
    let start_time = t.time_s();
    let body_time: f64 = times.iter().sum();
    let total = start_time + body_time;
    let silent_total = start_time + silent_times.as_ref().map_or(body_time, |v| v.iter().sum());
    let mut progress = Progress::new([total, silent_total], silent_times.is_some());
    let filament_mm = w.filament_mm + t.filament_mm();
    let area = flow::filament_area_mm2(p.filament_diameter_mm);
    let density = plan.material.density_g_cm3.unwrap_or(1.24);
    let volume_cm3 = filament_mm * area / 1000.0;
    let grams = volume_cm3 * density;

    let mut out = String::new();
    out.push_str(&format!(
        "; ribbonfab {} - MCP-frustrated PLA ribbon bilayer for the {}\n",
        env!("CARGO_PKG_VERSION"),
        p.name
    ));
    out.push_str(&format!(
        "; layers: {} mm passive (Hilbert) + {} x {} mm active (radial); printed kappa = {} 1/mm (target {})\n",
        num(plan.passive_layer_mm, 3),
        plan.active_layers,
        num(plan.active_layer_mm, 3),
        num(plan.kappa_per_mm(), 4),
        num(plan.target_kappa_per_mm, 4),
    ));
    progress.edge(&mut out, false);
    out.push_str(&t.start);
    out.push('\n');
    let both = [&times[..], silent_times.as_deref().unwrap_or(&times)];
    write_body(&mut out, &w.items, both, start_time, &mut progress);
    progress.edge(&mut out, true);
    out.push_str(&t.end);
    out.push('\n');
    out.push_str(&format!("; filament used [mm] = {}\n", num(filament_mm, 2)));
    out.push_str(&format!("; filament used [cm3] = {}\n", num(volume_cm3, 3)));
    out.push_str(&format!("; filament used [g] = {}\n", num(grams, 3)));
    out.push_str(&format!("; total filament used [g] = {}\n", num(grams, 3)));
    out.push_str(&format!(
        "; estimated printing time (normal mode) = {}\n",
        duration(total)
    ));
    if progress.silent {
        out.push_str(&format!(
            "; estimated printing time (silent mode) = {}\n",
            duration(silent_total)
        ));
    }
    out.push_str(&format!("; retractions = {}\n", w.retractions));
    Output {
        text: out,
        stats: Stats {
            filament_mm,
            filament_g: grams,
            time_s: total,
            retractions: w.retractions,
            layers: n_layers,
        },
    }
}

/// Each motion's time under `limits` (feed and acceleration capped to them).
fn mode_times(ms: &[Motion], l: &crate::profile::MachineLimits) -> Vec<f64> {
    let capped: Vec<Motion> = ms
        .iter()
        .map(|m| {
            let d = [0, 1, 2].map(|k| m.to[k] - m.from[k]);
            let (v, a) = firmware::capped(d, m.e_mm, m.feed_mm_s, m.accel_mm_s2, l);
            Motion {
                feed_mm_s: v,
                accel_mm_s2: a,
                ..*m
            }
        })
        .collect();
    motion_times(&capped, l.jerk_x_mm_s.min(l.jerk_y_mm_s))
}

/// The body lines, with a progress mark at each layer change and whenever the normal or
/// the stealth percentage moves (so at least one per percent).
fn write_body(
    out: &mut String,
    items: &[Item],
    times: [&[f64]; 2],
    start_time: f64,
    progress: &mut Progress,
) {
    let mut elapsed = [start_time; 2];
    let mut ti = 0usize;
    for it in items {
        match it {
            Item::Text(s) => {
                out.push_str(s);
                out.push('\n');
            }
            Item::Motion { text, .. } => {
                elapsed[0] += times[0][ti];
                elapsed[1] += times[1][ti];
                ti += 1;
                out.push_str(text);
                out.push('\n');
                progress.mark(out, elapsed, false);
            }
            Item::Progress => progress.mark(out, elapsed, true),
        }
    }
}
