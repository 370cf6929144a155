//! A small reader for the G-code this crate writes (and the subset PrusaSlicer writes): G0/G1
//! moves with absolute or relative XYZ (G90/G91) and E (M82/M83), G92, heater commands, and
//! the viewer comments `;LAYER_CHANGE`, `;Z:`, `;HEIGHT:`, `;TYPE:`, `;WIDTH:`. Tests and
//! later checks read a file back with it and measure what would be printed.

use std::collections::BTreeMap;

/// One G0/G1 line.
#[derive(Debug, Clone, PartialEq)]
pub struct Move {
    /// Where the nozzle was (X, Y, Z).
    pub from: [f64; 3],
    /// Where it goes.
    pub to: [f64; 3],
    /// Filament pushed (mm); negative for a retraction.
    pub e_mm: f64,
    /// Feed rate in force (mm/s).
    pub feed_mm_s: f64,
    /// Index into [`Gcode::layers`] (None before the first `;LAYER_CHANGE`).
    pub layer: Option<usize>,
    /// The last `;TYPE:` seen.
    pub role: Option<String>,
    /// The last `;WIDTH:` seen.
    pub width_mm: Option<f64>,
    /// 1-based line number.
    pub line: usize,
}

impl Move {
    /// Length in the bed plane.
    pub fn xy_length_mm(&self) -> f64 {
        (self.to[0] - self.from[0]).hypot(self.to[1] - self.from[1])
    }
    /// Lays material while moving in the plane.
    pub fn is_extrusion(&self) -> bool {
        self.e_mm > 0.0 && self.xy_length_mm() > 0.0
    }
    /// Pulls filament back without moving.
    pub(crate) fn is_retraction(&self) -> bool {
        self.e_mm < 0.0 && self.xy_length_mm() == 0.0
    }
}

/// A `;LAYER_CHANGE` block's declared height.
#[derive(Debug, Clone, PartialEq)]
pub struct LayerMark {
    /// The `;Z:` value.
    pub z_mm: f64,
    /// The `;HEIGHT:` value.
    pub height_mm: f64,
    /// 1-based line of `;LAYER_CHANGE`.
    pub line: usize,
}

/// A heater command: `M104`/`M140` set, `M109`/`M190` set and wait.
#[derive(Debug, Clone, PartialEq)]
pub struct Heater {
    /// `M104`, `M109`, `M140` or `M190`.
    pub code: String,
    /// The `S` temperature.
    pub temp_c: f64,
    /// 1-based line number.
    pub line: usize,
}

/// A parsed file.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Gcode {
    /// Every G0/G1, in order.
    pub moves: Vec<Move>,
    /// Every `;LAYER_CHANGE` block.
    pub layers: Vec<LayerMark>,
    /// Every heater command.
    pub heaters: Vec<Heater>,
    /// Every command word in order with its line (`G28`, `M84`, ...).
    pub commands: Vec<(String, usize)>,
    /// `; key = value` comment lines (PrusaSlicer-style footer).
    pub footer: BTreeMap<String, String>,
}

impl Gcode {
    /// Retractions (E pulled back without moving).
    pub fn retractions(&self) -> usize {
        self.moves.iter().filter(|m| m.is_retraction()).count()
    }
    /// Line of the first bead.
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
    pub(crate) fn end_position(&self) -> Option<[f64; 3]> {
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
    let mut r = Reader {
        g: Gcode::default(),
        pos: [0.0; 3],
        abs_xyz: true,
        abs_e: true,
        e_pos: 0.0,
        feed: 0.0,
        role: None,
        width: None,
        pending: None,
    };
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let (code, comment) = match raw.find(';') {
            Some(k) => (&raw[..k], Some(raw[k + 1..].trim())),
            None => (raw, None),
        };
        if let Some(c) = comment {
            r.comment(c, code.trim().is_empty(), line)?;
        }
        let mut words = code.split_whitespace();
        let Some(cmd) = words.next() else { continue };
        let cmd = cmd.to_ascii_uppercase();
        r.g.commands.push((cmd.clone(), line));
        let mut args: BTreeMap<char, f64> = BTreeMap::new();
        let numeric_args = matches!(
            cmd.as_str(),
            "G0" | "G1" | "G92" | "M104" | "M109" | "M140" | "M190"
        );
        if numeric_args {
            for w in words {
                let mut ch = w.chars();
                let Some(letter) = ch.next() else { continue };
                args.insert(letter.to_ascii_uppercase(), number(ch.as_str(), line)?);
            }
        }
        r.command(&cmd, &args, line);
    }
    Ok(r.g)
}

/// The parser's state between lines: the modal settings and the annotations in force.
struct Reader {
    g: Gcode,
    pos: [f64; 3],
    abs_xyz: bool,
    abs_e: bool,
    e_pos: f64,
    feed: f64,
    role: Option<String>,
    width: Option<f64>,
    /// A `;LAYER_CHANGE` waiting for its `;Z:` and `;HEIGHT:`, with its line.
    pending: Option<(Option<f64>, Option<f64>, usize)>,
}

impl Reader {
    /// A comment; `alone` when the line holds nothing else (only those annotate).
    fn comment(&mut self, c: &str, alone: bool, line: usize) -> Result<(), String> {
        if alone {
            if c == "LAYER_CHANGE" {
                self.pending = Some((None, None, line));
            } else if let Some(v) = c.strip_prefix("Z:") {
                if let Some(p) = self.pending.as_mut() {
                    p.0 = Some(number(v, line)?);
                }
            } else if let Some(v) = c.strip_prefix("HEIGHT:") {
                if let Some(p) = self.pending.as_mut() {
                    p.1 = Some(number(v, line)?);
                }
            } else if let Some(v) = c.strip_prefix("TYPE:") {
                self.role = Some(v.to_string());
            } else if let Some(v) = c.strip_prefix("WIDTH:") {
                self.width = Some(number(v, line)?);
            } else if let Some((k, v)) = c.split_once(" = ") {
                self.g
                    .footer
                    .insert(k.trim().to_string(), v.trim().to_string());
            }
        }
        if let Some((Some(z), Some(h), l)) = self.pending {
            self.g.layers.push(LayerMark {
                z_mm: z,
                height_mm: h,
                line: l,
            });
            self.pending = None;
        }
        Ok(())
    }

    /// One command with its numeric arguments.
    fn command(&mut self, cmd: &str, args: &BTreeMap<char, f64>, line: usize) {
        match cmd {
            "G90" => self.abs_xyz = true,
            "G91" => self.abs_xyz = false,
            "M82" => self.abs_e = true,
            "M83" => self.abs_e = false,
            "G92" => {
                if let Some(e) = args.get(&'E') {
                    self.e_pos = *e;
                }
                for (k, a) in ['X', 'Y', 'Z'].iter().enumerate() {
                    if let Some(v) = args.get(a) {
                        self.pos[k] = *v;
                    }
                }
            }
            "M104" | "M109" | "M140" | "M190" => {
                // M109 / M190 R waits for the temperature while heating or cooling.
                let wait = cmd == "M109" || cmd == "M190";
                let r = args.get(&'R').filter(|_| wait);
                if let Some(s) = args.get(&'S').or(r) {
                    self.g.heaters.push(Heater {
                        code: cmd.to_string(),
                        temp_c: *s,
                        line,
                    });
                }
            }
            "G0" | "G1" => self.motion(args, line),
            _ => {}
        }
    }

    /// A G0/G1: the move it makes, if any.
    fn motion(&mut self, args: &BTreeMap<char, f64>, line: usize) {
        let pos = self.pos;
        if let Some(f) = args.get(&'F') {
            self.feed = f / 60.0;
        }
        let mut to = pos;
        for (k, a) in ['X', 'Y', 'Z'].iter().enumerate() {
            if let Some(v) = args.get(a) {
                to[k] = if self.abs_xyz { *v } else { pos[k] + v };
            }
        }
        let de = match args.get(&'E') {
            None => 0.0,
            Some(e) if self.abs_e => {
                let d = e - self.e_pos;
                self.e_pos = *e;
                d
            }
            Some(e) => *e,
        };
        if to != pos || de != 0.0 {
            self.g.moves.push(Move {
                from: pos,
                to,
                e_mm: de,
                feed_mm_s: self.feed,
                layer: self.g.layers.len().checked_sub(1),
                role: self.role.clone(),
                width_mm: self.width,
                line,
            });
        }
        self.pos = to;
    }
}
