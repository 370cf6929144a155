//! One CSV row per sweep point, written as soon as the point finishes.

use crate::error::{Error, Result};
use crate::report::phase::PhaseSample;
use crate::theory::transitions::Regime;

/// The CSV header (column order is the file format).
pub(crate) const HEADER: &str = "index,kappa_w,rtk2,mid_radius_mm,width_mm,thickness_mm,kappa_per_mm,poisson,closed,converged,stop,iterations,triangles,wall_s,lambda,energy_stretching,energy_bending,energy_total,regime,facets,analytic_regime,analytic_lambda,analytic_sides";

/// A finished sweep point.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// The point's grid index.
    pub index: usize,
    /// kappa w.
    pub kappa_w: f64,
    /// X = R t kappa^2.
    pub rtk2: f64,
    /// R.
    pub mid_radius_mm: f64,
    /// w.
    pub width_mm: f64,
    /// t.
    pub thickness_mm: f64,
    /// kappa.
    pub kappa_per_mm: f64,
    /// nu.
    pub poisson: f64,
    /// A ring rather than an arc.
    pub closed: bool,
    /// Whether the kept solve converged.
    pub converged: bool,
    /// Why the kept solve stopped.
    pub stop: String,
    /// Newton iterations of the kept solve.
    pub iterations: usize,
    /// Triangles of the mesh.
    pub triangles: usize,
    /// Wall time of the whole prediction.
    pub wall_s: f64,
    /// The measured overcurvature (eq. lambda's lambda; none for a ring).
    pub lambda: Option<f64>,
    /// The stretching part of eq. energy.
    pub energy_stretching: f64,
    /// The bending part of eq. energy.
    pub energy_bending: f64,
    /// Their sum.
    pub energy_total: f64,
    /// The regime the solved shape was classified as.
    pub regime: Regime,
    /// The number of facets, when faceted.
    pub facets: Option<usize>,
    /// The regime the transition model predicts.
    pub analytic_regime: Regime,
    /// lambda of eq. lambda.
    pub analytic_lambda: f64,
    /// The predicted number of sides (eq. theta), unrounded.
    pub analytic_sides: f64,
}

fn f(v: f64) -> String {
    // Shortest round-trip representation: parsing gives the same bits back.
    format!("{v:?}")
}

impl Row {
    /// The CSV line of this row (no newline), in [`HEADER`]'s column order.
    pub fn to_csv(&self) -> String {
        [
            self.index.to_string(),
            f(self.kappa_w),
            f(self.rtk2),
            f(self.mid_radius_mm),
            f(self.width_mm),
            f(self.thickness_mm),
            f(self.kappa_per_mm),
            f(self.poisson),
            self.closed.to_string(),
            self.converged.to_string(),
            self.stop.replace(',', ";"),
            self.iterations.to_string(),
            self.triangles.to_string(),
            format!("{:.3}", self.wall_s),
            self.lambda.map(f).unwrap_or_default(),
            f(self.energy_stretching),
            f(self.energy_bending),
            f(self.energy_total),
            self.regime.to_string(),
            self.facets.map(|n| n.to_string()).unwrap_or_default(),
            self.analytic_regime.to_string(),
            f(self.analytic_lambda),
            f(self.analytic_sides),
        ]
        .join(",")
    }

    /// Parse one CSV line; the error names the row (its index column) and the column that
    /// does not parse.
    pub fn from_csv(line: &str) -> Result<Row> {
        let c: Vec<&str> = line.trim_end().split(',').collect();
        let columns = HEADER.split(',').count();
        if c.len() != columns {
            return Err(Error::Parse {
                path: "csv".into(),
                message: format!(
                    "row {line:?} has {} columns, expected {columns} ({HEADER})",
                    c.len()
                ),
            });
        }
        let bad = |i: usize, expected: &str| Error::Parse {
            path: "csv".into(),
            message: format!(
                "row {}, column `{}`: {:?} is not {expected}",
                c[0],
                HEADER.split(',').nth(i).unwrap_or(""),
                c[i]
            ),
        };
        let num = |i: usize| c[i].parse::<f64>().map_err(|_| bad(i, "a number"));
        let int = |i: usize| c[i].parse::<usize>().map_err(|_| bad(i, "a count"));
        let boolean = |i: usize| c[i].parse::<bool>().map_err(|_| bad(i, "true or false"));
        let regime = |i: usize| {
            REGIMES
                .into_iter()
                .find(|r| r.to_string() == c[i])
                .ok_or_else(|| bad(i, "toroidal, intermediate or faceted"))
        };
        // An empty cell is a value the solve did not measure.
        let maybe = |i: usize| !c[i].is_empty();
        Ok(Row {
            index: int(0)?,
            kappa_w: num(1)?,
            rtk2: num(2)?,
            mid_radius_mm: num(3)?,
            width_mm: num(4)?,
            thickness_mm: num(5)?,
            kappa_per_mm: num(6)?,
            poisson: num(7)?,
            closed: boolean(8)?,
            converged: boolean(9)?,
            stop: c[10].to_string(),
            iterations: int(11)?,
            triangles: int(12)?,
            wall_s: num(13)?,
            lambda: maybe(14).then(|| num(14)).transpose()?,
            energy_stretching: num(15)?,
            energy_bending: num(16)?,
            energy_total: num(17)?,
            regime: regime(18)?,
            facets: maybe(19).then(|| int(19)).transpose()?,
            analytic_regime: regime(20)?,
            analytic_lambda: num(21)?,
            analytic_sides: num(22)?,
        })
    }

    /// This row on the phase diagram.
    pub fn phase_sample(&self) -> PhaseSample {
        PhaseSample {
            kappa_w: self.kappa_w,
            rtk2: self.rtk2,
            lambda: self.lambda,
            regime: self.regime,
            converged: self.converged,
        }
    }
}

/// Every regime, to read one back from the text its `Display` writes.
const REGIMES: [Regime; 3] = [Regime::Toroidal, Regime::Intermediate, Regime::Faceted];

/// Read the rows of a CSV file, skipping the header and any line that does not parse
/// (a row cut short by a crash): those points are simply run again.
pub fn read_rows(text: &str) -> Vec<Row> {
    text.lines()
        .filter(|l| !l.starts_with("index,") && !l.trim().is_empty())
        .filter_map(|l| Row::from_csv(l).ok())
        .collect()
}

/// The whole CSV text for `rows`, sorted by index.
pub(crate) fn write_rows(rows: &[Row]) -> String {
    let mut rows = rows.to_vec();
    rows.sort_by_key(|r| r.index);
    let mut s = String::from(HEADER);
    s.push('\n');
    for r in rows {
        s.push_str(&r.to_csv());
        s.push('\n');
    }
    s
}
