//! What the firmware is told beside the moves, the way Prusa's MK3S profiles tell it: linear
//! advance and extruder current at the start, flow (`M221`), fan (`M106`) and acceleration
//! (`M204`) per layer, and progress (`M73`) for the normal and the stealth mode.

use super::gcode::num;
use crate::profile::{MachineLimits, Material, Printer};

/// Lines written once before the first layer: the printer's pressure advance (`M572`) or
/// else the material's linear advance K (the 1.5 value first, so that firmware with linear
/// advance 1.5 ignores the 1.0 value after it), and the extruder motor current.
pub(crate) fn start_lines(p: &Printer, m: &Material) -> Vec<String> {
    let mut out = Vec::new();
    if let Some(k) = p.pressure_advance {
        // Firmware with pressure advance takes its own value, not the material's LA K.
        out.push(format!("M572 S{} ; pressure advance", num(k, 4)));
    } else {
        if let Some(k) = m.linear_advance_k {
            out.push(format!("M900 K{} ; linear advance (LA 1.5)", num(k, 4)));
        }
        if let Some(k) = m.linear_advance_k_la10 {
            out.push(format!("M900 K{} ; linear advance (LA 1.0)", num(k, 4)));
        }
    }
    if let (Some(e), Some(_)) = (p.extruder_current, p.extruder_current_reset) {
        out.push(format!("M907 E{e} ; set extruder motor current"));
    }
    out
}

/// The line restoring the extruder current at the end, when the start set it.
pub(crate) fn end_lines(p: &Printer) -> Vec<String> {
    match (p.extruder_current, p.extruder_current_reset) {
        (Some(_), Some(r)) => vec![format!("M907 E{r} ; reset extruder motor current")],
        _ => Vec::new(),
    }
}

/// Flow multiplier (percent) for a layer `height_mm` thick: the profile's for layers at
/// least `flow_min_layer_mm` thick, 100 for thinner ones.
pub(crate) fn flow_percent(p: &Printer, height_mm: f64) -> f64 {
    let min = p.flow_min_layer_mm.unwrap_or(0.0);
    if height_mm + 1e-9 >= min {
        p.flow_percent.unwrap_or(100.0)
    } else {
        100.0
    }
}

/// Fan (percent) of 0-based layer `li`: off for the first `fan_off_layers` layers, then
/// ramped linearly up to full at the 1-based layer `fan_full_layer`, as PrusaSlicer's
/// cooling ramps it.
pub(crate) fn fan_percent(m: &Material, li: usize) -> u32 {
    let full = m.fan_percent.unwrap_or(100).min(100);
    let off = m.fan_off_layers.unwrap_or(1) as usize;
    if li < off {
        return 0;
    }
    match m.fan_full_layer.map(|f| f as usize) {
        Some(f) if f > off && li + 1 < f => {
            let factor = (li + 1 - off) as f64 / (f - off) as f64;
            (full as f64 * factor).round() as u32
        }
        _ => full,
    }
}

/// `M106 S..` (0-255) for a fan percentage, or `M107` for off.
pub(crate) fn fan_line(percent: u32) -> String {
    if percent == 0 {
        "M107 ; fan off".into()
    } else {
        format!("M106 S{} ; fan {percent}%", (255 * percent + 50) / 100)
    }
}

/// Print acceleration of 0-based layer `li`, before the machine's axis limits.
pub(crate) fn print_acceleration(p: &Printer, li: usize) -> f64 {
    match (li, p.first_layer_acceleration_mm_s2) {
        (0, Some(a)) => a,
        _ => p.limits.acceleration_print_mm_s2,
    }
}

/// Progress marks: `M73 P.. R..` for the normal mode and, when the printer has stealth
/// limits, `M73 Q.. S..` beside it. A new mark is due each time either percentage moves.
pub(crate) struct Progress {
    /// Total (s) in the normal and the stealth mode.
    pub(crate) total_s: [f64; 2],
    /// Whether the stealth mode is written.
    pub(crate) silent: bool,
    last: Option<[u64; 2]>,
}

impl Progress {
    pub(crate) fn new(total_s: [f64; 2], silent: bool) -> Self {
        Progress {
            total_s,
            silent,
            last: Some([0, 0]),
        }
    }

    fn percent(&self, elapsed_s: [f64; 2]) -> [u64; 2] {
        [0, 1].map(|k| {
            if self.total_s[k] > 0.0 {
                (100.0 * elapsed_s[k] / self.total_s[k]).floor().min(99.0) as u64
            } else {
                0
            }
        })
    }

    /// Write the mark for `elapsed_s` (always when `force`, else only when a percentage moved).
    pub(crate) fn mark(&mut self, out: &mut String, elapsed_s: [f64; 2], force: bool) {
        let pct = self.percent(elapsed_s);
        if !force && self.last == Some(pct) {
            return;
        }
        self.last = Some(pct);
        let rem = |k: usize| ((self.total_s[k] - elapsed_s[k]) / 60.0).ceil().max(0.0) as u64;
        out.push_str(&format!("M73 P{} R{}\n", pct[0], rem(0)));
        if self.silent {
            out.push_str(&format!("M73 Q{} S{}\n", pct[1], rem(1)));
        }
    }

    /// The first and the last marks.
    pub(crate) fn edge(&self, out: &mut String, done: bool) {
        let line = |k: usize, a: &str, b: &str| {
            let (p, r) = if done {
                (100, 0)
            } else {
                (0, (self.total_s[k] / 60.0).ceil() as u64)
            };
            format!("M73 {a}{p} {b}{r}\n")
        };
        out.push_str(&line(0, "P", "R"));
        if self.silent {
            out.push_str(&line(1, "Q", "S"));
        }
    }
}

/// The speed and acceleration a move gets under `limits`: no axis faster than its maximum
/// feed rate (`M203`), no acceleration above the slower of X and Y (`M201`).
pub(crate) fn capped(
    d: [f64; 3],
    e_mm: f64,
    feed_mm_s: f64,
    accel_mm_s2: f64,
    l: &MachineLimits,
) -> (f64, f64) {
    let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    let maxes = [
        l.max_feedrate_x_mm_s,
        l.max_feedrate_y_mm_s,
        l.max_feedrate_z_mm_s,
    ];
    let mut v = feed_mm_s;
    if len > 0.0 {
        for k in 0..3 {
            let u = d[k].abs() / len;
            if u > 1e-12 {
                v = v.min(maxes[k] / u);
            }
        }
        if e_mm != 0.0 {
            v = v.min(l.max_feedrate_e_mm_s * len / e_mm.abs());
        }
    } else {
        v = v.min(l.max_feedrate_e_mm_s);
    }
    let a = accel_mm_s2
        .min(l.max_acceleration_x_mm_s2)
        .min(l.max_acceleration_y_mm_s2);
    (v, a)
}
