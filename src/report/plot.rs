//! A small 2D chart on top of the `svg` crate: a frame with linear or log axes, ticks,
//! labels, polylines, filled regions and markers. Enough for the lambda(kappa w) curve, the
//! phase diagram and the benchmark's error-against-time plot; deterministic output.

use svg::node::element::{Circle, Group, Line, Polygon, Polyline, Rectangle, Text};
use svg::Document;

/// Axis scale.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Scale {
    Linear,
    Log10,
}

/// One axis: range in data units, scale and label.
#[derive(Debug, Clone)]
pub struct Axis {
    pub min: f64,
    pub max: f64,
    pub scale: Scale,
    pub label: String,
}

impl Axis {
    fn unit(&self, v: f64) -> f64 {
        match self.scale {
            Scale::Linear => (v - self.min) / (self.max - self.min),
            Scale::Log10 => (v.log10() - self.min.log10()) / (self.max.log10() - self.min.log10()),
        }
    }
    fn ticks(&self) -> Vec<f64> {
        match self.scale {
            Scale::Log10 => {
                let lo = self.min.log10().ceil() as i32;
                let hi = self.max.log10().floor() as i32;
                (lo..=hi).map(|e| 10f64.powi(e)).collect()
            }
            Scale::Linear => {
                let span = self.max - self.min;
                let raw = span / 5.0;
                let mag = 10f64.powf(raw.log10().floor());
                let step = [1.0, 2.0, 2.5, 5.0, 10.0]
                    .iter()
                    .map(|m| m * mag)
                    .find(|s| *s >= raw)
                    .unwrap_or(10.0 * mag);
                let first = (self.min / step).ceil() as i64;
                let last = (self.max / step).floor() as i64;
                (first..=last).map(|k| k as f64 * step).collect()
            }
        }
    }
}

fn fmt_tick(v: f64, scale: Scale) -> String {
    if scale == Scale::Log10 {
        let e = v.log10().round() as i32;
        return if (-2..=3).contains(&e) {
            format!("{}", v)
        } else {
            format!("1e{e}")
        };
    }
    let s = format!("{v:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.to_string()
    }
}

/// How a legend entry shows what it names.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Swatch {
    Line,
    Area,
    Marker,
}

/// Legend rows reserved between the title and the plotting area, so the legend never covers
/// the data.
const LEGEND_ROWS: f64 = 2.0;
/// Height of one legend row, px.
const LEGEND_ROW: f64 = 16.0;

/// A chart being drawn. Pixel coordinates: the plotting area is `[left, left+w] x [top, top+h]`.
pub struct Chart {
    pub x: Axis,
    pub y: Axis,
    width_px: f64,
    height_px: f64,
    left: f64,
    top: f64,
    w: f64,
    h: f64,
    body: Group,
    legend: Vec<(String, String, Swatch)>,
    title: String,
}

impl Chart {
    pub fn new(title: &str, x: Axis, y: Axis, width_px: f64, height_px: f64) -> Self {
        let (left, right, bottom) = (70.0, 20.0, 50.0);
        let top = 36.0 + LEGEND_ROWS * LEGEND_ROW + 2.0;
        Chart {
            x,
            y,
            width_px,
            height_px,
            left,
            top,
            w: width_px - left - right,
            h: height_px - top - bottom,
            body: Group::new(),
            legend: Vec::new(),
            title: title.to_string(),
        }
    }

    /// Data -> pixel.
    pub fn px(&self, x: f64, y: f64) -> (f64, f64) {
        (
            self.left + self.x.unit(x) * self.w,
            self.top + (1.0 - self.y.unit(y)) * self.h,
        )
    }

    fn points(&self, pts: &[(f64, f64)]) -> String {
        pts.iter()
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .map(|&(x, y)| {
                let (a, b) = self.px(x, y);
                format!("{a:.2},{b:.2}")
            })
            .collect::<Vec<_>>()
            .join(" ")
    }

    /// A polyline in data coordinates.
    pub fn line(&mut self, pts: &[(f64, f64)], colour: &str, width: f64, label: Option<&str>) {
        let body = std::mem::replace(&mut self.body, Group::new());
        self.body = body.add(
            Polyline::new()
                .set("points", self.points(pts))
                .set("fill", "none")
                .set("stroke", colour)
                .set("stroke-width", width),
        );
        if let Some(l) = label {
            self.legend.push((l.into(), colour.into(), Swatch::Line));
        }
    }

    /// A filled polygon in data coordinates (regions of a phase diagram).
    pub fn region(&mut self, pts: &[(f64, f64)], colour: &str, opacity: f64, label: Option<&str>) {
        let body = std::mem::replace(&mut self.body, Group::new());
        self.body = body.add(
            Polygon::new()
                .set("points", self.points(pts))
                .set("fill", colour)
                .set("fill-opacity", opacity)
                .set("stroke", "none"),
        );
        if let Some(l) = label {
            self.legend.push((l.into(), colour.into(), Swatch::Area));
        }
    }

    /// Point markers.
    pub fn markers(&mut self, pts: &[(f64, f64)], colour: &str, radius: f64, label: Option<&str>) {
        let mut g = Group::new();
        for &(x, y) in pts {
            if !(x.is_finite() && y.is_finite()) {
                continue;
            }
            let (a, b) = self.px(x, y);
            g = g.add(
                Circle::new()
                    .set("cx", format!("{a:.2}"))
                    .set("cy", format!("{b:.2}"))
                    .set("r", radius)
                    .set("fill", colour)
                    .set("stroke", "black")
                    .set("stroke-width", 0.8),
            );
        }
        let body = std::mem::replace(&mut self.body, Group::new());
        self.body = body.add(g);
        if let Some(l) = label {
            self.legend.push((l.into(), colour.into(), Swatch::Marker));
        }
    }

    /// A text note at a data position.
    pub fn note(&mut self, x: f64, y: f64, text: &str) {
        let (a, b) = self.px(x, y);
        let body = std::mem::replace(&mut self.body, Group::new());
        self.body = body.add(
            Text::new(text)
                .set("x", format!("{:.2}", a + 6.0))
                .set("y", format!("{:.2}", b - 6.0))
                .set("font-size", 12)
                .set("font-family", "sans-serif"),
        );
    }

    /// The finished SVG document.
    pub fn finish(self) -> Document {
        let axes = self.axes();
        let legend = self.legend_card();
        let clip_id = "plotarea";
        let clip = svg::node::element::ClipPath::new().set("id", clip_id).add(
            Rectangle::new()
                .set("x", self.left)
                .set("y", self.top)
                .set("width", self.w)
                .set("height", self.h),
        );
        Document::new()
            .set("xmlns", "http://www.w3.org/2000/svg")
            .set("width", self.width_px)
            .set("height", self.height_px)
            .set(
                "viewBox",
                (0, 0, self.width_px as i64, self.height_px as i64),
            )
            .add(
                Rectangle::new()
                    .set("width", "100%")
                    .set("height", "100%")
                    .set("fill", "white"),
            )
            .add(svg::node::element::Definitions::new().add(clip))
            .add(axes)
            .add(self.body.set("clip-path", format!("url(#{clip_id})")))
            .add(
                Rectangle::new()
                    .set("x", self.left)
                    .set("y", self.top)
                    .set("width", self.w)
                    .set("height", self.h)
                    .set("fill", "none")
                    .set("stroke", "black"),
            )
            .add(legend)
    }

    /// Grid lines, tick labels, axis labels and the title.
    fn axes(&self) -> Group {
        let mut axes = Group::new()
            .set("font-family", "sans-serif")
            .set("font-size", 11);
        for t in self.x.ticks() {
            let (a, _) = self.px(t, self.y.min);
            axes = axes
                .add(
                    Line::new()
                        .set("x1", format!("{a:.2}"))
                        .set("x2", format!("{a:.2}"))
                        .set("y1", self.top)
                        .set("y2", self.top + self.h)
                        .set("stroke", "#ddd"),
                )
                .add(
                    Text::new(fmt_tick(t, self.x.scale))
                        .set("x", format!("{a:.2}"))
                        .set("y", self.top + self.h + 16.0)
                        .set("text-anchor", "middle"),
                );
        }
        for t in self.y.ticks() {
            let (_, b) = self.px(self.x.min, t);
            axes = axes
                .add(
                    Line::new()
                        .set("x1", self.left)
                        .set("x2", self.left + self.w)
                        .set("y1", format!("{b:.2}"))
                        .set("y2", format!("{b:.2}"))
                        .set("stroke", "#ddd"),
                )
                .add(
                    Text::new(fmt_tick(t, self.y.scale))
                        .set("x", self.left - 6.0)
                        .set("y", format!("{:.2}", b + 4.0))
                        .set("text-anchor", "end"),
                );
        }
        axes = axes
            .add(
                Text::new(self.x.label.clone())
                    .set("x", self.left + self.w / 2.0)
                    .set("y", self.height_px - 12.0)
                    .set("text-anchor", "middle")
                    .set("font-size", 13),
            )
            .add(
                Text::new(self.y.label.clone())
                    .set(
                        "transform",
                        format!("translate(16,{:.1}) rotate(-90)", self.top + self.h / 2.0),
                    )
                    .set("text-anchor", "middle")
                    .set("font-size", 13),
            )
            .add(
                Text::new(self.title.clone())
                    .set("x", self.left)
                    .set("y", 22)
                    .set("font-size", 15)
                    .set("font-weight", "bold"),
            );
        axes
    }

    /// Where each legend entry goes: left to right in rows between the title and the
    /// plotting area, wrapping at the plot's width (text width estimated from its length).
    fn legend_layout(&self) -> Vec<(f64, f64)> {
        let (mut x, mut row) = (0.0, 0.0);
        let mut at = Vec::new();
        for (label, _, _) in &self.legend {
            let width = 26.0 + 6.2 * label.chars().count() as f64;
            if x > 0.0 && x + width > self.w {
                x = 0.0;
                row += 1.0;
            }
            at.push((self.left + x, 36.0 + 12.0 + row * LEGEND_ROW));
            x += width + 12.0;
        }
        at
    }

    /// The legend on a white card above the plotting area, where it covers no data.
    fn legend_card(&self) -> Group {
        let mut legend = Group::new()
            .set("font-family", "sans-serif")
            .set("font-size", 11);
        let at = self.legend_layout();
        if let Some(&(_, last_y)) = at.last() {
            let right = at
                .iter()
                .zip(&self.legend)
                .map(|(&(x, _), (l, _, _))| x + 26.0 + 6.2 * l.chars().count() as f64)
                .fold(self.left, f64::max);
            // A white card, so that grid lines under the legend do not blur its labels.
            legend = legend.add(
                Rectangle::new()
                    .set("x", self.left - 4.0)
                    .set("y", at[0].1 - 12.0)
                    .set("width", format!("{:.1}", right - self.left + 8.0))
                    .set("height", last_y - at[0].1 + LEGEND_ROW)
                    .set("fill", "white")
                    .set("fill-opacity", 0.85),
            );
        }
        for (&(x, y), (label, colour, swatch)) in at.iter().zip(&self.legend) {
            legend = legend.add(swatch_shape(*swatch, x, y, colour));
            legend = legend.add(Text::new(label.clone()).set("x", x + 20.0).set("y", y));
        }
        legend
    }
}

/// The small picture before a legend label: a bar for a line, a box for an area, a dot for
/// markers.
fn swatch_shape(swatch: Swatch, x: f64, y: f64, colour: &str) -> Box<dyn svg::Node> {
    match swatch {
        Swatch::Area => Box::new(
            Rectangle::new()
                .set("x", x)
                .set("y", y - 9.0)
                .set("width", 14)
                .set("height", 10)
                .set("fill", colour)
                .set("fill-opacity", 0.45)
                .set("stroke", "black")
                .set("stroke-width", 0.5),
        ),
        Swatch::Line => Box::new(
            Rectangle::new()
                .set("x", x)
                .set("y", y - 5.0)
                .set("width", 14)
                .set("height", 2)
                .set("fill", colour),
        ),
        // A rectangle rounded into a dot: the chart's circles stay the data's alone.
        Swatch::Marker => Box::new(
            Rectangle::new()
                .set("x", x + 2.5)
                .set("y", y - 8.5)
                .set("width", 9)
                .set("height", 9)
                .set("rx", 4.5)
                .set("fill", colour)
                .set("stroke", "black")
                .set("stroke-width", 0.8),
        ),
    }
}
