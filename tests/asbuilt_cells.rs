//! As-built fields cell by cell in (r, theta): a toolpath that does not vary along the
//! ribbon gives the same fields in every bin as its bands, and solves to the same shape on
//! either; active lines left out over a sector of a half-ring change the cells of that
//! sector only, to Timoshenko's passive-only plies (no curvature), and the solved ribbon
//! curls less there. The shell samples a field per face, along the lines' direction.

use crate::asbuilt::{radial_layer, SPEC};
use ribbonfab::predict::asbuilt::{self, Measured};
use ribbonfab::predict::{inputs, predict, Inputs, Prediction};
use ribbonfab::print::{self, gcode, parse, Role, Sector};
use ribbonfab::profile::ProfileSet;
use ribbonfab::shell::mesh::Mesh;
use ribbonfab::shell::model::{Fields, Geometry, Model};
use ribbonfab::shell::{Cell, ReferenceField, TABLE_BANDS};
use ribbonfab::spec::Spec;
use std::f64::consts::{PI, TAU};

/// The spec's G-code with every layer replaced by radial lines as wide as their cells
/// (the active ones `thicker` inside the mid radius), the active lines whose angle from
/// the arc's middle is in `gap_deg` left out; read back in `bins` bins along the ribbon.
fn measured(spec: &Spec, thicker: f64, gap_deg: [f64; 2], bins: usize) -> Measured {
    let (plan, _) = print::plan(spec, &ProfileSet::bundled()).unwrap();
    let mut part = print::part(spec, &plan);
    let sector = Sector::of(&spec.ribbon);
    for l in part.layers.iter_mut() {
        let s = plan.spacing_mm(l.height_mm);
        let role = l.role;
        let f = if role == Role::Active { thicker } else { 1.0 };
        *l = radial_layer(&sector, s, l.height_mm, l.z_mm, f);
        l.role = role;
        if role == Role::Active {
            l.strokes.retain(|st| {
                let t = sector.angle_from_mid_rad(st.points[0]).to_degrees();
                !(gap_deg[0]..=gap_deg[1]).contains(&t)
            });
        }
    }
    let out = gcode::emit(std::slice::from_ref(&part), &plan).unwrap();
    let g = parse::parse(&out.text).unwrap();
    asbuilt::bands::measure_cells(&g, &plan, &sector, plan.centre_mm, TABLE_BANDS, bins)
}

fn nominal(spec: &Spec) -> Inputs {
    inputs(spec, &ProfileSet::bundled()).unwrap().0
}

fn solve(nominal: &Inputs, field: ReferenceField) -> Prediction {
    predict(&asbuilt::inputs_with(nominal, field), None).unwrap()
}

const NO_GAP: [f64; 2] = [1e3, 1e3];

#[test]
fn a_toolpath_even_along_the_ribbon_gives_its_bands_in_every_bin_and_their_shape() {
    let spec = Spec::parse(SPEC).unwrap();
    let i = nominal(&spec);
    let bins = asbuilt::bins_for(&i);
    // A cell is at least a mesh column: the uniform mesh's columns, one bin each.
    assert!(bins >= 8, "{bins}");
    // Beads as wide as their pitch tile the ribbon; wider ones (an active layer laid
    // thicker) overlap by a pattern of the line pitch, which cells of a few lines see.
    let m = measured(&spec, 1.0, NO_GAP, bins);
    let c = &m.cells;
    assert_eq!((c.n_r, c.n_theta), (m.bands.len(), bins));
    // A bin holds a few lines, so what repeats with the line pitch shows in it: the beads'
    // overlap (a bead is a little wider than its pitch) and, at the edges, the connector
    // that joins every second line to the next.
    let n_r = m.bands.len();
    for k in 0..bins {
        for (j, b) in m.bands.iter().enumerate() {
            let tol = if j == 0 || j + 1 == n_r { 0.05 } else { 0.02 };
            let n = c.index(j, k);
            let rel = c.kappa_per_mm[n] / b.kappa_per_mm - 1.0;
            assert!(
                rel.abs() < tol,
                "cell ({j}, {k}): kappa {rel:+e} off its band"
            );
            let mean = b.active_volume.iter().sum::<f64>() / b.active_volume.len() as f64;
            let dv = c.mean_active(n) - mean;
            assert!(dv.abs() < tol, "cell ({j}, {k}): active volume {dv:+e} off");
            assert!(
                c.line_deg[n].abs() < 0.05,
                "cell ({j}, {k}): {}",
                c.line_deg[n]
            );
            assert!(c.shear_strain[n].abs() < 1e-4, "cell ({j}, {k})");
        }
    }
    let (_, bands) = asbuilt::tables(&m.bands, spec.ribbon.mid_radius_mm);
    let (_, cells) = asbuilt::fields(c, spec.ribbon.mid_radius_mm);
    let l = |p: Prediction| p.record.overcurvature.unwrap();
    let (lb, lc) = (l(solve(&i, bands)), l(solve(&i, cells)));
    assert!((lc / lb - 1.0).abs() < 1e-3, "bands {lb} vs cells {lc}");
}

/// The cross-section curvature of the column of vertices at theta: the circle through its
/// two edge vertices and its middle one.
fn cross_section_per_mm(p: &Prediction, theta: f64) -> f64 {
    let m = &p.mesh;
    let mut col: Vec<(f64, [f64; 3])> = m
        .coords
        .iter()
        .zip(&m.positions)
        .filter(|(c, _)| (c[1] - theta).abs() < 1e-9)
        .map(|(c, x)| (c[0], *x))
        .collect();
    col.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (a, b, c) = (col[0].1, col[col.len() / 2].1, col[col.len() - 1].1);
    let d = |p: [f64; 3], q: [f64; 3]| {
        ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
    };
    let (ab, bc, ca) = (d(a, b), d(b, c), d(c, a));
    let s = 0.5 * (ab + bc + ca);
    let area = (s * (s - ab) * (s - bc) * (s - ca)).max(0.0).sqrt();
    4.0 * area / (ab * bc * ca)
}

#[test]
fn active_lines_left_out_over_a_sector_flatten_that_sector_only() {
    let spec = Spec::parse(SPEC).unwrap();
    let i = nominal(&spec);
    let bins = asbuilt::bins_for(&i);
    let gap = [20.0, 50.0];
    let full = measured(&spec, 1.0, NO_GAP, bins);
    let cut = measured(&spec, 1.0, gap, bins);
    let (c, f) = (&cut.cells, &full.cells);
    let bin_deg = 180.0 / bins as f64;
    let (mut inside, mut outside) = (0, 0);
    for k in 0..bins {
        let t = -90.0 + (k as f64 + 0.5) * bin_deg;
        for j in 0..c.n_r {
            let n = c.index(j, k);
            if t > gap[0] + bin_deg && t < gap[1] - bin_deg {
                // Only the passive ply is left: nothing to bend against, and the
                // mid-surface shrinks as the passive layer does, the same both ways.
                inside += 1;
                assert!(c.mean_active(n) < 1e-9, "cell ({j}, {k})");
                assert_eq!(c.kappa_per_mm[n], 0.0, "cell ({j}, {k})");
                let (plan, _) = print::plan(&spec, &ProfileSet::bundled()).unwrap();
                let e = plan.passive_strain;
                assert!((c.radial_strain[n] - e).abs() < 1e-9, "cell ({j}, {k})");
                assert!((c.hoop_strain[n] - e).abs() < 1e-9, "cell ({j}, {k})");
            } else if t < gap[0] - bin_deg || t > gap[1] + bin_deg {
                outside += 1;
                assert!(
                    (c.kappa_per_mm[n] - f.kappa_per_mm[n]).abs() < 1e-12,
                    "cell ({j}, {k})"
                );
                assert!((c.radial_strain[n] - f.radial_strain[n]).abs() < 1e-12);
            }
        }
    }
    assert!(inside > 0 && outside > inside, "{inside} {outside}");
    let (_, with_gap) = asbuilt::fields(c, spec.ribbon.mid_radius_mm);
    let (_, without) = asbuilt::fields(f, spec.ribbon.mid_radius_mm);
    let (pg, pf) = (solve(&i, with_gap), solve(&i, without));
    assert!(pg.record.converged && pf.record.converged);
    // Less curvature in the gap (Timoshenko: no active ply, no bending): the sector's
    // cross-section stays nearly flat, the rest curls as before; the opposite sector,
    // as far from the gap, is as curled as without it.
    let mid = (0.5 * (gap[0] + gap[1])).to_radians();
    let (in_gap, opposite) = (
        cross_section_per_mm(&pg, nearest_column(&pg, mid)),
        cross_section_per_mm(&pg, nearest_column(&pg, -mid)),
    );
    let reference = cross_section_per_mm(&pf, nearest_column(&pf, -mid));
    assert!(in_gap < 0.3 * opposite, "{in_gap} vs {opposite}");
    assert!(
        (opposite / reference - 1.0).abs() < 0.1,
        "{opposite} vs {reference}"
    );
    // With a sixth of the ribbon uncurled the half-ring closes less: lambda falls, as the
    // mean kappa it follows does (eq. lambda).
    let (lg, lf) = (
        pg.record.overcurvature.unwrap(),
        pf.record.overcurvature.unwrap(),
    );
    assert!(lg < lf, "{lg} vs {lf}");
}

/// The theta of the mesh column nearest to `theta`.
fn nearest_column(p: &Prediction, theta: f64) -> f64 {
    p.mesh
        .coords
        .iter()
        .map(|c| c[1])
        .min_by(|a, b| (a - theta).abs().total_cmp(&(b - theta).abs()))
        .unwrap()
}

#[test]
fn a_field_bends_each_face_along_its_lines_and_wraps_round_a_ring() {
    let r_mm = 30.0;
    let geometry = Geometry::Arc {
        mid_radius_mm: r_mm,
    };
    let mesh = || Mesh::grid(5, 96, [-3.0, 3.0], [0.0, TAU], true);
    let (k, phi) = (0.2, 0.3);
    let fields = |_: [f64; 2]| Fields {
        kappa_per_mm: k,
        line_rad: phi,
    };
    let model = Model::with_fields(mesh(), geometry, &fields, None, 0.36, 0.3);
    // bbar = kappa (e_i . d)(e_j . d), d the unit vector at phi from the radial at the
    // face's centroid (a seam face's centroid taken the short way round): rank one, and
    // kappa along d whatever phi, tr(abar^-1 bbar) = kappa to O(h / R) (abar comes from the
    // chords, the components along d from the coordinates at the centroid).
    for (f, &[v0, v1, v2]) in model.mesh.faces.iter().enumerate() {
        let c = [v0, v1, v2].map(|v| model.mesh.coords[v]);
        let uc = (c[0][0] + c[1][0] + c[2][0]) / 3.0;
        let e = |q: [f64; 2]| {
            let (du, dt) = (q[0] - c[0][0], wrap(q[1] - c[0][1]));
            phi.cos() * du + phi.sin() * (r_mm + uc) * dt
        };
        let (a1, a2) = (e(c[1]), e(c[2]));
        let want = [k * a1 * a1, k * a1 * a2, k * a2 * a2];
        let (a, b) = (model.refs[f].abar, model.refs[f].bbar);
        for i in 0..3 {
            assert!(
                (b[i] - want[i]).abs() < 1e-12,
                "face {f}: {b:?} vs {want:?}"
            );
        }
        assert!((b[0] * b[2] - b[1] * b[1]).abs() < 1e-12, "face {f}");
        let det = a[0] * a[2] - a[1] * a[1];
        let trace = (a[2] * b[0] - 2.0 * a[1] * b[1] + a[0] * b[2]) / det;
        assert!((trace / k - 1.0).abs() < 0.05, "face {f}: {trace}");
    }
    // Radial lines are eq. abbb's diag(kappa, 0), exactly.
    let radial = |_: [f64; 2]| Fields {
        kappa_per_mm: k,
        line_rad: 0.0,
    };
    let a = Model::with_fields(mesh(), geometry, &radial, None, 0.36, 0.3);
    let b = Model::new(mesh(), geometry, &|_| k, 0.36, 0.3);
    assert_eq!(a.refs, b.refs);
    // A ring's field wraps: between its last bin's centre and its first's, the two mix.
    let cells: Vec<Cell> = (0..4)
        .map(|k| Cell {
            kappa_per_mm: k as f64,
            ..Cell::default()
        })
        .collect();
    let ring = ReferenceField::new([-3.0, 3.0], [0.0, TAU], true, 1, cells);
    assert!((ring.at(0.0, 0.0).kappa_per_mm - 1.5).abs() < 1e-12);
    assert!((ring.at(0.0, TAU - 1e-9).kappa_per_mm - 1.5).abs() < 1e-6);
    assert!((ring.at(0.0, 0.25 * PI).kappa_per_mm - 0.0).abs() < 1e-12);
    assert!((ring.kappa_at(0.0) - 1.5).abs() < 1e-12);
}

fn wrap(d: f64) -> f64 {
    d - TAU * (d / TAU).round()
}
