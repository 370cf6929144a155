//! Where a solve's time goes: running totals per phase, added to by scope guards.

use std::cell::Cell;
use std::time::Instant;

/// Where a solve's time went, in seconds (wall clock; assembly runs in parallel).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Timings {
    /// Sparsity pattern and symbolic Cholesky (ordering, supernodes), once per solve.
    pub setup_s: f64,
    /// Element energies, gradients and Hessians, and their scatter into the sparse system.
    pub assembly_s: f64,
    /// Numeric Cholesky factorisations, shifted retries included.
    pub factorisation_s: f64,
    /// Triangular solves for the Newton direction, and its geodesic acceleration (strain
    /// differences, their pull-back and one more solve).
    pub solve_s: f64,
    /// Energy evaluations of the backtracking line search and the step expansion.
    pub line_search_s: f64,
    /// The stability test at convergence, saddle escapes and round-off probes.
    pub checks_s: f64,
    /// Numeric Cholesky factorisations, failed shifted tries and the stability test's
    /// included.
    pub factorisations: usize,
}

impl Timings {
    /// The phases with their names, in the order the solve meets them.
    pub fn parts(&self) -> [(&'static str, f64); 6] {
        [
            ("symbolic setup", self.setup_s),
            ("assembly", self.assembly_s),
            ("factorisation", self.factorisation_s),
            ("triangular solves", self.solve_s),
            ("line search", self.line_search_s),
            ("checks", self.checks_s),
        ]
    }
}

/// Adds the time until it is dropped to a running total.
pub(crate) struct Clock<'a>(&'a Cell<f64>, Instant);

impl Drop for Clock<'_> {
    fn drop(&mut self) {
        self.0.set(self.0.get() + self.1.elapsed().as_secs_f64());
    }
}

/// Start timing into `total`; the time is added when the guard drops.
pub(crate) fn clock(total: &Cell<f64>) -> Clock<'_> {
    Clock(total, Instant::now())
}

/// Running totals behind [`Timings`].
#[derive(Default)]
pub(crate) struct Clocks {
    pub(crate) setup: Cell<f64>,
    pub(crate) assembly: Cell<f64>,
    pub(crate) factorisation: Cell<f64>,
    pub(crate) solve: Cell<f64>,
    pub(crate) line_search: Cell<f64>,
    pub(crate) checks: Cell<f64>,
}

impl Clocks {
    pub(crate) fn timings(&self) -> Timings {
        Timings {
            setup_s: self.setup.get(),
            assembly_s: self.assembly.get(),
            factorisation_s: self.factorisation.get(),
            solve_s: self.solve.get(),
            line_search_s: self.line_search.get(),
            checks_s: self.checks.get(),
            factorisations: 0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_clock_adds_its_span_to_the_total_when_dropped() {
        let clocks = Clocks::default();
        {
            let _c = clock(&clocks.solve);
            std::thread::sleep(std::time::Duration::from_millis(2));
        }
        let t = clocks.timings();
        assert!(t.solve_s > 0.0);
        assert_eq!(t.parts().iter().filter(|p| p.1 > 0.0).count(), 1);
    }
}
