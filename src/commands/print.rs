//! `ribbonfab print`: spec -> plan -> toolpaths -> G-code, written atomically.

use super::{Context, Outcome};
use crate::error::{Error, Result};
use crate::print;
use crate::spec::Spec;
use std::path::Path;

/// Run `ribbonfab print SPEC -o OUT`. Nothing is written unless every check passed.
pub fn run(spec_path: &Path, out: Option<&Path>, ctx: &Context) -> Result<Outcome> {
    run_with(spec_path, out, false, ctx)
}

/// Where `--report` writes the coverage chart for G-code file `out`.
pub fn report_path(out: &Path) -> std::path::PathBuf {
    out.with_extension("coverage.svg")
}

/// [`run`], and with `report` the coverage chart ([`report_path`]) beside the G-code.
pub fn run_with(
    spec_path: &Path,
    out: Option<&Path>,
    report: bool,
    ctx: &Context,
) -> Result<Outcome> {
    let out = out.ok_or_else(|| Error::Missing {
        key: "--output".into(),
        hint: "give the G-code file to write with -o FILE".into(),
    })?;
    let (spec, spec_warnings) = Spec::load(spec_path)?;
    let printed = print::generate(&spec, &ctx.profiles(spec_path))?;
    let plan = &printed.plan;
    let st = &printed.gcode.stats;
    let kappa = plan.kappa_per_mm();
    let target = plan.target_kappa_per_mm;
    let how = if plan.layers_from_kappa {
        "chosen from kappa"
    } else {
        "as given"
    };
    // Read the file's text back and measure it, so the user sees what will be printed.
    let g =
        print::parse::parse(&printed.gcode.text).map_err(|message| Error::ReadBack { message })?;
    let sector = print::Sector::of(&spec.ribbon);
    let volumes = print::inspect::volume_ratios(&g, &sector, plan.printer.filament_diameter_mm);
    let cov = print::inspect::coverage(&g, 0, &sector, plan.centre_mm, 0.1);
    let chart = report.then(|| crate::report::coverage::coverage_svg(&g, plan, &sector));
    crate::io::write_atomic(out, printed.gcode.text.as_bytes())?;
    if let Some(svg) = &chart {
        crate::io::write_atomic(&report_path(out), svg.as_bytes())?;
    }
    let mut warnings = super::lines(spec_warnings);
    warnings.extend(printed.warnings.iter().cloned());
    let mut summary = vec![
        format!(
            "wrote {}: {} layers ({} mm Hilbert + {} x {} mm radial, active_layers {how}), {:.0} mm of filament ({:.2} g), {} retraction{}, about {}",
            out.display(),
            st.layers,
            plan.passive_layer_mm,
            plan.active_layers,
            plan.active_layer_mm,
            st.filament_mm,
            st.filament_g,
            st.retractions,
            if st.retractions == 1 { "" } else { "s" },
            print::gcode::duration(st.time_s)
        ),
        format!(
            "kappa: these layers give {kappa:.4} 1/mm (kappa w = {:.3}) for a target of {target:.4} 1/mm ({:+.1}%; Timoshenko, strains {} passive / {} active)",
            kappa * spec.ribbon.width_mm,
            100.0 * (kappa - target) / target,
            plan.passive_strain,
            plan.active_strain
        ),
    ];
    summary.push(format!(
        "check: first layer covers {:.1}% of the ribbon (0.1 mm raster); extruded volume / (area x height) per layer: {}",
        100.0 * cov,
        volumes
            .iter()
            .map(|v| format!("{v:.3}"))
            .collect::<Vec<_>>()
            .join(", ")
    ));
    if chart.is_some() {
        summary.push(format!(
            "wrote {}: each layer's deposit across the width, read back from the G-code",
            report_path(out).display()
        ));
    }
    Ok(Outcome { warnings, summary })
}
