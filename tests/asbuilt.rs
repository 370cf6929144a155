//! As-built prediction: the reference fields measured from G-code read back. On a toolpath
//! whose active layers are exactly uniform the measured curvature is the plan's and the
//! shape is the nominal one; an active layer laid thicker on one side moves kappa there and
//! lambda the way Timoshenko's formula says; the in-plane shrink changes the reference
//! lengths by the metric it states, and a table of equal bands is the constant curvature.

use ribbonfab::geom::Point;
use ribbonfab::predict::asbuilt::{self, Band, Plies};
use ribbonfab::predict::{inputs, predict};
use ribbonfab::print::{self, gcode, parse, Layer, Role, Sector, Stroke};
use ribbonfab::profile::ProfileSet;
use ribbonfab::shell::mesh::Mesh;
use ribbonfab::shell::model::{Geometry, Model};
use ribbonfab::shell::{Kappa, ReferenceField, TABLE_BANDS};
use ribbonfab::spec::Spec;
use std::sync::Arc;

pub(crate) const SPEC: &str = "name = \"ab\"\n[ribbon]\nmid_radius_mm = 30.0\nwidth_mm = 6.0\nopening_deg = 180.0\n\
    kappa_per_mm = 0.25\npoisson = 0.36\n[print]\nprinter = \"prusa-mk3s\"\nmaterial = \"pla\"\n\
    passive_layer_mm = 0.15\nactive_layer_mm = 0.05\nactive_layers = 3\ncentre_mm = [125.0, 105.0]\n\
    [solver]\ntarget_triangles = 900\n";

/// Radial lines from edge to edge, each bead as wide as its cell `r dtheta` (times
/// `thicker` inside the mid radius), alternating direction.
pub(crate) fn radial_layer(sector: &Sector, s: f64, h: f64, z: f64, thicker: f64) -> Layer {
    let n = (sector.opening_rad * sector.mid_radius_mm() / s).round() as usize;
    let dt = sector.opening_rad / n as f64;
    let steps = 24;
    let dr = sector.width_mm() / steps as f64;
    let strokes = (0..n)
        .map(|i| {
            let t = sector.start_rad + (i as f64 + 0.5) * dt;
            let r = |k: usize| sector.r_in_mm + k as f64 * dr;
            let points: Vec<Point> = (0..=steps).map(|k| Point::polar(r(k), t)).collect();
            let spacings_mm = (0..steps)
                .map(|k| {
                    let rm = 0.5 * (r(k) + r(k + 1));
                    let f = if rm < sector.mid_radius_mm() {
                        thicker
                    } else {
                        1.0
                    };
                    rm * dt * f
                })
                .collect();
            let s = Stroke {
                points,
                spacings_mm,
            };
            if i % 2 == 1 {
                s.reversed()
            } else {
                s
            }
        })
        .collect();
    Layer {
        z_mm: z,
        height_mm: h,
        role: Role::Active,
        strokes,
    }
}

/// The spec's G-code with its active layers replaced by [`radial_layer`]s, read back and
/// measured band by band.
fn bands_of(spec: &Spec, thicker: f64) -> Vec<Band> {
    measured_of(spec, thicker, 1).bands
}

/// [`bands_of`], and in `bins` cells along the ribbon.
fn measured_of(spec: &Spec, thicker: f64, bins: usize) -> asbuilt::Measured {
    let profiles = ProfileSet::bundled();
    let (plan, _) = print::plan(spec, &profiles).unwrap();
    let mut part = print::part(spec, &plan);
    let sector = Sector::of(&spec.ribbon);
    let s = plan.spacing_mm(plan.active_layer_mm);
    for l in part.layers.iter_mut().filter(|l| l.role == Role::Active) {
        *l = radial_layer(&sector, s, l.height_mm, l.z_mm, thicker);
    }
    let out = gcode::emit(std::slice::from_ref(&part), &plan).unwrap();
    let g = parse::parse(&out.text).unwrap();
    asbuilt::bands::measure_cells(&g, &plan, &sector, plan.centre_mm, TABLE_BANDS, bins)
}

/// lambda of the spec on the nominal kappa and on the bands' curvature field (shared with
/// the latex route's tests).
pub(crate) fn lambdas(spec: &Spec, bands: &[Band]) -> (f64, f64) {
    let (nominal, _) = inputs(spec, &ProfileSet::bundled()).unwrap();
    let (curvature, _) = asbuilt::tables(bands, spec.ribbon.mid_radius_mm);
    let built = asbuilt::inputs_with(&nominal, curvature);
    let l = |i| predict(i, None).unwrap().record.overcurvature.unwrap();
    (l(&nominal), l(&built))
}

#[test]
fn a_uniform_toolpath_gives_the_nominal_kappa_and_lambda() {
    let spec = Spec::parse(SPEC).unwrap();
    let bands = bands_of(&spec, 1.0);
    let (plan, _) = print::plan(&spec, &ProfileSet::bundled()).unwrap();
    for b in &bands {
        for v in &b.active_volume {
            assert!((v - 1.0).abs() < 0.01, "active volume {v} in {:?}", b.r_mm);
        }
        assert!(b.radial_alignment > 0.9999, "{:?}", b);
        assert!(
            (b.passive_volume - 1.0).abs() < 0.1,
            "passive volume {} in {:?}",
            b.passive_volume,
            b.r_mm
        );
        // What is left is the Hilbert-filled passive layer's own unevenness, which the
        // curvature barely feels (kappa is nearly flat in the thicker ply).
        let rel = b.kappa_per_mm / plan.kappa_per_mm() - 1.0;
        assert!(rel.abs() < 0.05, "kappa {rel:+e} off in {:?}", b.r_mm);
    }
    let (nominal, built) = lambdas(&spec, &bands);
    assert!(
        (built / nominal - 1.0).abs() < 0.005,
        "lambda nominal {nominal} vs as built {built}"
    );
    // The same on the cells, a mesh column each along the ribbon.
    let (i, _) = inputs(&spec, &ProfileSet::bundled()).unwrap();
    let m = measured_of(&spec, 1.0, asbuilt::bins_for(&i));
    let (cells, _) = asbuilt::fields(&m.cells, spec.ribbon.mid_radius_mm);
    let built = asbuilt::inputs_with(&i, cells);
    let on_cells = predict(&built, None).unwrap().record.overcurvature.unwrap();
    assert!(
        (on_cells / nominal - 1.0).abs() < 0.005,
        "lambda nominal {nominal} vs as built on cells {on_cells}"
    );
}

#[test]
fn a_thicker_inner_active_layer_moves_lambda_as_timoshenko_says() {
    let spec = Spec::parse(SPEC).unwrap();
    let thicker = 1.3;
    let bands = bands_of(&spec, thicker);
    let (plan, _) = print::plan(&spec, &ProfileSet::bundled()).unwrap();
    let plies = |f: f64| Plies {
        passive_mm: plan.passive_layer_mm,
        active_mm: f * plan.active_layers as f64 * plan.active_layer_mm,
        passive_strain: plan.passive_strain,
        active_strain: plan.active_strain,
        radial_alignment: 1.0,
    };
    let dk = plies(thicker).kappa_per_mm() - plies(1.0).kappa_per_mm();
    assert!(dk.abs() > 0.01 * plan.kappa_per_mm(), "{dk}");
    let r = spec.ribbon.mid_radius_mm;
    for b in bands.iter().filter(|b| b.r_mm[1] <= r) {
        let v = b.active_volume.iter().sum::<f64>() / b.active_volume.len() as f64;
        assert!((v - thicker).abs() < 0.02, "inner band {:?}: {v}", b.r_mm);
        assert_eq!(
            (b.kappa_per_mm - plan.kappa_per_mm()).signum(),
            dk.signum(),
            "{:?}",
            b
        );
    }
    let (nominal, built) = lambdas(&spec, &bands);
    // In the toroidal regime lambda rises with kappa (eq. lambda), so it follows dk.
    assert_eq!(
        (built - nominal).signum(),
        dk.signum(),
        "{nominal} -> {built}"
    );
    assert!(
        (built / nominal - 1.0).abs() > 0.002,
        "{nominal} -> {built}"
    );
}

fn ring_mesh() -> Mesh {
    Mesh::grid(5, 96, [-3.0, 3.0], [0.0, std::f64::consts::TAU], true)
}

#[test]
fn equal_bands_are_the_constant_curvature_and_zero_strain_the_flat_metric() {
    let k = 0.2;
    let table = ReferenceField::radial([-3.0, 3.0], &[k; 6], &[0.0; 6], &[0.0; 6]);
    assert!(!table.has_strain());
    let geometry = Geometry::Arc {
        mid_radius_mm: 30.0,
    };
    let flat = Model::new(ring_mesh(), geometry, &|_| k, 0.36, 0.3);
    let kt = Kappa::Field(Arc::new(table));
    let tab = Model::new(ring_mesh(), geometry, &|u| kt.at(30.0, u), 0.36, 0.3);
    let zero = Model::with_strain(ring_mesh(), geometry, &|_| k, &|_| [0.0, 0.0], 0.36, 0.3);
    for (a, b) in flat.refs.iter().zip(&tab.refs) {
        assert_eq!(a.abar, b.abar);
        assert_eq!(a.bbar, b.bbar);
    }
    for (a, b) in flat.refs.iter().zip(&zero.refs) {
        assert_eq!(a.abar, b.abar);
    }
}

#[test]
fn in_plane_strain_scales_the_reference_by_its_metric() {
    let geometry = Geometry::Arc {
        mid_radius_mm: 30.0,
    };
    let (er, eh) = (-0.08, -0.02);
    let flat = Model::new(ring_mesh(), geometry, &|_| 0.2, 0.36, 0.3);
    let shrunk = Model::with_strain(ring_mesh(), geometry, &|_| 0.2, &|_| [er, eh], 0.36, 0.3);
    // Area scales by the metric's determinant, (1+e_r)(1+e_h), face by face.
    let want = (1.0 + er) * (1.0 + eh);
    for (a, b) in flat.refs.iter().zip(&shrunk.refs) {
        let ratio = b.area() / a.area();
        assert!((ratio - want).abs() < 1e-3 * want, "{ratio} vs {want}");
    }
    // An edge along the ribbon shrinks by 1 + e_h, an edge across it by 1 + e_r.
    let (mut along, mut across) = (0, 0);
    for (f, &[v0, v1, _]) in flat.mesh.faces.iter().enumerate() {
        let (c0, c1) = (flat.mesh.coords[v0], flat.mesh.coords[v1]);
        let ratio = (shrunk.refs[f].abar[0] / flat.refs[f].abar[0]).sqrt();
        if c0[0] == c1[0] {
            assert!((ratio - (1.0 + eh)).abs() < 1e-12, "{ratio}");
            along += 1;
        } else if c0[1] == c1[1] {
            assert!((ratio - (1.0 + er)).abs() < 1e-12, "{ratio}");
            across += 1;
        }
    }
    assert!(along > 0 && across > 0, "{along} {across}");
}

#[test]
fn bands_of_the_written_gcode_show_the_fan_and_the_edges() {
    // The spec's own G-code: the active beads stop short of the edges, so the edge bands
    // hold less than a layer, and the interior holds about one.
    let spec = Spec::parse(SPEC).unwrap();
    let (bands, kappa) = asbuilt::measure(&spec, &ProfileSet::bundled()).unwrap();
    let mean = |b: &Band| b.active_volume.iter().sum::<f64>() / b.active_volume.len() as f64;
    let (first, last) = (&bands[0], &bands[bands.len() - 1]);
    assert!(
        mean(first) < 0.95 && mean(last) < 0.95,
        "{first:?} {last:?}"
    );
    // Timoshenko on the thinner active ply: kappa(n) rises then falls with the active
    // thickness, so the edges curve more or less than the plan as its layer count says.
    let (plan, _) = print::plan(&spec, &ProfileSet::bundled()).unwrap();
    let at = |f: f64| {
        Plies {
            passive_mm: plan.passive_layer_mm,
            active_mm: f * plan.active_layers as f64 * plan.active_layer_mm,
            passive_strain: plan.passive_strain,
            active_strain: plan.active_strain,
            radial_alignment: 1.0,
        }
        .kappa_per_mm()
    };
    for b in [first, last] {
        assert_eq!(
            (b.kappa_per_mm - kappa).signum(),
            (at(mean(b)) - at(1.0)).signum(),
            "{b:?}"
        );
    }
    for b in &bands[1..bands.len() - 1] {
        assert!((mean(b) - 1.0).abs() < 0.15, "{b:?}");
    }
}

#[test]
fn a_scene_ribbon_with_as_built_writes_its_comparison_and_caches_it() {
    use ribbonfab::predict::asbuilt::AsBuilt;
    use ribbonfab::scene::{self, Scene};
    let d = crate::common::tempdir("asbuilt-scene");
    let p = d.join("scene.toml");
    std::fs::write(
        &p,
        "name = \"s\"\noutputs = [\"predict\"]\n[[ribbons]]\nname = \"a\"\n[ribbons.ribbon]\n\
         mid_radius_mm = 30.0\nwidth_mm = 6.0\nopening_deg = 180.0\nkappa_per_mm = 0.25\npoisson = 0.36\n\
         [ribbons.print]\nactive_layers = 3\n[ribbons.solver]\ntarget_triangles = 600\nas_built = true\n",
    )
    .unwrap();
    let out = d.join("out");
    let r1 = scene::execute(&Scene::load(&p).unwrap(), &out, &scene::Options::default()).unwrap();
    assert_eq!((r1.solves_run, r1.solves_cached), (3, 0));
    let text = std::fs::read_to_string(out.join("a/as_built.json")).unwrap();
    let a: AsBuilt = serde_json::from_str(&text).unwrap();
    let nominal: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("a/prediction.json")).unwrap())
            .unwrap();
    let ln = nominal["overcurvature"].as_f64().unwrap();
    assert_eq!(a.nominal.overcurvature, Some(ln));
    let lf = a.shape.overcurvature.unwrap();
    assert!((a.overcurvature_change.unwrap() - (lf / ln - 1.0)).abs() < 1e-12);
    // The radial lines shrink the mid-surface more across than along the ribbon: the flat
    // midline turns further, and the ribbon closes up more than on the curvature alone.
    assert!(a.in_plane_strain[0] < a.in_plane_strain[1]);
    assert!(lf > a.curvature_only.overcurvature.unwrap());
    let r2 = scene::execute(&Scene::load(&p).unwrap(), &out, &scene::Options::default()).unwrap();
    assert_eq!((r2.solves_run, r2.solves_cached), (0, 3));
    assert_eq!(
        std::fs::read_to_string(out.join("a/as_built.json")).unwrap(),
        text
    );
}
