//! A small reader for the G-code this crate writes (and the subset PrusaSlicer writes): G0/G1
//! moves with absolute or relative XYZ (G90/G91) and E (M82/M83), G92, heater commands, and
//! the viewer comments `;LAYER_CHANGE`, `;Z:`, `;HEIGHT:`, `;TYPE:`, `;WIDTH:`. Tests and
//! later checks read a file back with it and measure what would be printed.

use std::collections::BTreeMap;

/// One G0/G1 line.
#[derive(Debug, Clone, PartialEq)]
pub struct Move {
    pub from: [f64; 3],
    pub to: [f64; 3],
    /// Filament pushed (mm); negative for a retraction.
    pub e_mm: f64,
    /// Feed rate in force (mm/s).
    pub feed_mm_s: f64,
    /// Index into [`Gcode::layers`] (None before the first `;LAYER_CHANGE`).
    pub layer: Option<usize>,
    pub role: Option<String>,
    pub width_mm: Option<f64>,
    /// 1-based line number.
    pub line: usize,
}

impl Move {
    pub fn xy_length_mm(&self) -> f64 {
        (self.to[0] - self.from[0]).hypot(self.to[1] - self.from[1])
    }
    /// Lays material while moving in the plane.
    pub fn is_extrusion(&self) -> bool {
        self.e_mm > 0.0 && self.xy_length_mm() > 0.0
    }
    /// Pulls filament back without moving.
    pub fn is_retraction(&self) -> bool {
        self.e_mm < 0.0 && self.xy_length_mm() == 0.0
    }
}

/// A `;LAYER_CHANGE` block's declared height.
#[derive(Debug, Clone, PartialEq)]
pub struct LayerMark {
    pub z_mm: f64,
    pub height_mm: f64,
    pub line: usize,
}

/// A heater command: `M104`/`M140` set, `M109`/`M190` set and wait.
#[derive(Debug, Clone, PartialEq)]
pub struct Heater {
    pub code: String,
    pub temp_c: f64,
    pub line: usize,
}

/// A parsed file.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Gcode {
    pub moves: Vec<Move>,
    pub layers: Vec<LayerMark>,
    pub heaters: Vec<Heater>,
    /// Every command word in order with its line (`G28`, `M84`, ...).
    pub commands: Vec<(String, usize)>,
    /// `; key = value` comment lines (PrusaSlicer-style footer).
    pub footer: BTreeMap<String, String>,
}

impl Gcode {
    pub fn retractions(&self) -> usize {
        self.moves.iter().filter(|m| m.is_retraction()).count()
    }
    pub fn first_extrusion_line(&self) -> Option<usize> {
        self.moves.iter().find(|m| m.is_extrusion()).map(|m| m.line)
    }
    /// Line of the first occurrence of a command.
    pub fn first(&self, code: &str) -> Option<usize> {
        self.commands
            .iter()
            .find(|(c, _)| c == code)
            .map(|(_, l)| *l)
    }
    /// The position after the last move.
    pub fn end_position(&self) -> Option<[f64; 3]> {
        self.moves.last().map(|m| m.to)
    }
}

fn number(word: &str, line: usize) -> Result<f64, String> {
    word.parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| format!("line {line}: bad number in `{word}`"))
}

/// Parse G-code text. Unknown commands are recorded but otherwise ignored; malformed numbers
/// are errors naming the line.
pub fn parse(text: &str) -> Result<Gcode, String> {
    let mut g = Gcode::default();
    let mut pos = [0.0f64; 3];
    let mut abs_xyz = true;
    let mut abs_e = true;
    let mut e_pos = 0.0f64;
    let mut feed = 0.0f64;
    let mut role: Option<String> = None;
    let mut width: Option<f64> = None;
    let mut pending: Option<(Option<f64>, Option<f64>, usize)> = None;
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let (code, comment) = match raw.find(';') {
            Some(k) => (&raw[..k], Some(raw[k + 1..].trim())),
            None => (raw, None),
        };
        if let Some(c) = comment {
            if code.trim().is_empty() {
                if c == "LAYER_CHANGE" {
                    pending = Some((None, None, line));
                } else if let Some(v) = c.strip_prefix("Z:") {
                    if let Some(p) = pending.as_mut() {
                        p.0 = Some(number(v, line)?);
                    }
                } else if let Some(v) = c.strip_prefix("HEIGHT:") {
                    if let Some(p) = pending.as_mut() {
                        p.1 = Some(number(v, line)?);
                    }
                } else if let Some(v) = c.strip_prefix("TYPE:") {
                    role = Some(v.to_string());
                } else if let Some(v) = c.strip_prefix("WIDTH:") {
                    width = Some(number(v, line)?);
                } else if let Some((k, v)) = c.split_once(" = ") {
                    g.footer.insert(k.trim().to_string(), v.trim().to_string());
                }
            }
            if let Some((Some(z), Some(h), l)) = pending {
                g.layers.push(LayerMark {
                    z_mm: z,
                    height_mm: h,
                    line: l,
                });
                pending = None;
            }
        }
        let mut words = code.split_whitespace();
        let Some(cmd) = words.next() else { continue };
        let cmd = cmd.to_ascii_uppercase();
        g.commands.push((cmd.clone(), line));
        let mut args: BTreeMap<char, f64> = BTreeMap::new();
        let rest: Vec<&str> = words.collect();
        let numeric_args = matches!(
            cmd.as_str(),
            "G0" | "G1" | "G92" | "M104" | "M109" | "M140" | "M190"
        );
        if numeric_args {
            for w in rest {
                let mut ch = w.chars();
                let Some(letter) = ch.next() else { continue };
                args.insert(letter.to_ascii_uppercase(), number(ch.as_str(), line)?);
            }
        }
        match cmd.as_str() {
            "G90" => abs_xyz = true,
            "G91" => abs_xyz = false,
            "M82" => abs_e = true,
            "M83" => abs_e = false,
            "G92" => {
                if let Some(e) = args.get(&'E') {
                    e_pos = *e;
                }
                for (k, a) in ['X', 'Y', 'Z'].iter().enumerate() {
                    if let Some(v) = args.get(a) {
                        pos[k] = *v;
                    }
                }
            }
            "M104" | "M109" | "M140" | "M190" => {
                if let Some(s) = args.get(&'S') {
                    g.heaters.push(Heater {
                        code: cmd.clone(),
                        temp_c: *s,
                        line,
                    });
                }
            }
            "G0" | "G1" => {
                if let Some(f) = args.get(&'F') {
                    feed = f / 60.0;
                }
                let mut to = pos;
                for (k, a) in ['X', 'Y', 'Z'].iter().enumerate() {
                    if let Some(v) = args.get(a) {
                        to[k] = if abs_xyz { *v } else { pos[k] + v };
                    }
                }
                let de = match args.get(&'E') {
                    None => 0.0,
                    Some(e) if abs_e => {
                        let d = e - e_pos;
                        e_pos = *e;
                        d
                    }
                    Some(e) => *e,
                };
                let moved = to != pos || de != 0.0;
                if moved {
                    g.moves.push(Move {
                        from: pos,
                        to,
                        e_mm: de,
                        feed_mm_s: feed,
                        layer: g.layers.len().checked_sub(1),
                        role: role.clone(),
                        width_mm: width,
                        line,
                    });
                }
                pos = to;
            }
            _ => {}
        }
    }
    Ok(g)
}
