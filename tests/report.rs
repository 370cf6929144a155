//! Report pictures are valid SVG/HTML of the promised size and show what they claim.

use ribbonfab::report::charts::{lambda_chart, phase_chart, revolution_curve, Point};
use ribbonfab::report::html::{page, Section};
use ribbonfab::report::shape::{shape_svg, ShapeView};
use ribbonfab::theory::transitions::{Calibration, Regime};

fn parse_size(svg: &str) -> (f64, f64, usize) {
    let doc = roxmltree::Document::parse(svg).expect("valid XML");
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "svg");
    let w: f64 = root.attribute("width").unwrap().parse().unwrap();
    let h: f64 = root.attribute("height").unwrap().parse().unwrap();
    let polys = doc
        .descendants()
        .filter(|n| n.tag_name().name() == "polygon")
        .count();
    (w, h, polys)
}

#[test]
fn charts_are_valid_svg() {
    let pts = vec![Point {
        kappa_w: std::f64::consts::PI / 2.0,
        rtk2: 0.5 * 100.0 * 0.157f64.powi(2),
        lambda: Some(1.0629),
        regime: Some(Regime::Toroidal),
        label: "half-ring".into(),
    }];
    let (w, h, _) = parse_size(&lambda_chart(&pts, &[]));
    assert_eq!((w, h), (640.0, 420.0));
    let cal = Calibration { k: 0.1, band: 2.0 };
    let svg = phase_chart(&cal, &pts);
    let (w, h, polys) = parse_size(&svg);
    assert_eq!((w, h), (640.0, 480.0));
    assert_eq!(polys, 3, "three regime regions");
}

#[test]
fn shape_view_has_three_views_of_every_face() {
    // A small tetrahedron-ish fan.
    let pos = [
        [0.0, 0.0, 0.0],
        [10.0, 0.0, 0.0],
        [0.0, 10.0, 0.0],
        [0.0, 0.0, 10.0],
    ];
    let faces = [[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]];
    let vals = [0.0, 1.0, 2.0, 3.0];
    let svg = shape_svg(
        &ShapeView {
            positions_mm: &pos,
            faces: &faces,
            face_value: &vals,
            value_label: "bending density",
        },
        "test",
    );
    let (_, _, polys) = parse_size(&svg);
    assert_eq!(polys, 12);
    let doc = roxmltree::Document::parse(&svg).unwrap();
    let scale_bar = doc
        .descendants()
        .filter(|n| n.tag_name().name() == "text")
        .filter_map(|n| n.text())
        .any(|t| t.trim().ends_with(" mm"));
    assert!(scale_bar, "scale bar label");
}

#[test]
fn html_is_self_contained() {
    let s = Section {
        heading: "a <b>".into(),
        rows: vec![("lambda".into(), "1.06".into())],
        figures: vec![
            "<?xml version=\"1.0\"?><svg xmlns=\"http://www.w3.org/2000/svg\"></svg>".into(),
        ],
        notes: vec![],
    };
    let h = page("r & d", &[s]);
    assert!(h.starts_with("<!DOCTYPE html>"));
    assert!(h.contains("a &lt;b&gt;") && h.contains("r &amp; d"));
    assert!(!h.contains("<?xml"));
    assert!(!h.contains("http://") || !h.contains("src=\"http"));
    assert!(!h.contains("<script"));
}

/// The lambda chart's finite-thickness curve is the surface of revolution of the ribbon: at
/// the reference half-ring it passes through that model's 1.06246 (kappa w = pi/2) and 1.26309
/// (pi), below eq. (lambda), and the chart draws it as one more line with its legend.
#[test]
fn lambda_chart_draws_the_ribbon_s_own_thickness_curve() {
    use ribbonfab::theory::revolution::Ribbon;
    use std::f64::consts::PI;
    let ribbon = Ribbon {
        mid_radius_mm: 100.0,
        width_mm: 10.0,
        thickness_mm: 0.5,
        poisson: 0.5,
    };
    let curve = revolution_curve(&ribbon, 2.0 * PI, 48);
    let at = |kw: f64| {
        curve
            .iter()
            .find(|p| (p.0 - kw).abs() < 1e-9)
            .map(|p| p.1)
            .unwrap()
    };
    assert!((at(PI / 2.0) - 1.06246).abs() < 1e-4);
    assert!((at(PI) - 1.26309).abs() < 1e-4);
    // Below eq. (lambda) all the way, and rising to the closed torus.
    assert!(curve.len() >= 40, "{} of 48 converged", curve.len());
    for w in curve.windows(2) {
        assert!(w[1].1 > w[0].1, "{:?}", w);
    }
    for &(kw, l) in &curve {
        assert!(l < ribbonfab::theory::overcurvature(kw), "kappa w = {kw}");
    }
    let lines = |svg: &str| {
        roxmltree::Document::parse(svg)
            .unwrap()
            .descendants()
            .filter(|n| n.tag_name().name() == "polyline")
            .count()
    };
    let (with, without) = (lambda_chart(&[], &curve), lambda_chart(&[], &[]));
    assert_eq!(lines(&with), lines(&without) + 1);
    assert!(with.contains("surface of revolution at this t"));
    // The curves rise to the upper right, so the legend's card moves to the upper left.
    let doc = roxmltree::Document::parse(&with).unwrap();
    let card = doc
        .descendants()
        .find(|n| n.tag_name().name() == "rect" && n.attribute("fill-opacity").is_some())
        .unwrap();
    let x: f64 = card.attribute("x").unwrap().parse().unwrap();
    let y: f64 = card.attribute("y").unwrap().parse().unwrap();
    assert!(x < 320.0 && y < 210.0, "legend at ({x}, {y})");
}

/// A strip rolled across its width to curvature `k` (a cylinder piece along y), `nu` x `nt`
/// vertices, with the bending density rising along it.
fn rolled_strip(k: f64, nu: usize, nt: usize) -> ribbonfab::shell::ActuatedMesh {
    let (w, l) = (10.0, 40.0);
    let mut positions = Vec::new();
    let mut coords = Vec::new();
    for j in 0..nt {
        for i in 0..nu {
            let u = -w / 2.0 + w * i as f64 / (nu - 1) as f64;
            let s = l * j as f64 / (nt - 1) as f64;
            let (x, z) = if k == 0.0 {
                (u, 0.0)
            } else {
                ((k * u).sin() / k, (1.0 - (k * u).cos()) / k)
            };
            positions.push([x, s, z]);
            coords.push([u, s]);
        }
    }
    let mut faces = Vec::new();
    for j in 0..nt - 1 {
        for i in 0..nu - 1 {
            let a = j * nu + i;
            faces.push([a, a + 1, a + nu]);
            faces.push([a + 1, a + nu + 1, a + nu]);
        }
    }
    let n = faces.len();
    ribbonfab::shell::ActuatedMesh {
        positions,
        faces,
        coords,
        stretching_density: (0..n).map(|f| 1e-6 * f as f64).collect(),
        bending_density: (0..n).map(|f| f as f64 / n as f64).collect(),
    }
}

fn u32_at(b: &[u8], at: usize) -> u32 {
    u32::from_le_bytes(b[at..at + 4].try_into().unwrap())
}

fn f32_at(b: &[u8], at: usize) -> f32 {
    f32::from_le_bytes(b[at..at + 4].try_into().unwrap())
}

/// The .glb reads back as glTF 2.0: header, JSON and BIN chunks of the stated lengths, and
/// accessors whose counts, bounds and data are the mesh's (in metres), unit normals and
/// colours in [0, 1] that follow the bending density.
#[test]
fn glb_reads_back_as_the_mesh() {
    let mesh = rolled_strip(0.2, 6, 9);
    let b = ribbonfab::report::gltf::glb(&mesh, "strip");
    assert_eq!(&b[0..4], b"glTF");
    assert_eq!(u32_at(&b, 4), 2);
    assert_eq!(u32_at(&b, 8) as usize, b.len());
    let jlen = u32_at(&b, 12) as usize;
    assert_eq!(&b[16..20], b"JSON");
    assert!(jlen.is_multiple_of(4));
    let json: serde_json::Value = serde_json::from_slice(&b[20..20 + jlen]).unwrap();
    let bin_at = 20 + jlen;
    let blen = u32_at(&b, bin_at) as usize;
    assert_eq!(&b[bin_at + 4..bin_at + 8], b"BIN\0");
    assert_eq!(bin_at + 8 + blen, b.len());
    let bin = &b[bin_at + 8..];
    assert_eq!(json["asset"]["version"], "2.0");
    assert!(json["buffers"][0]["byteLength"].as_u64().unwrap() as usize <= blen);
    let prim = &json["meshes"][0]["primitives"][0];
    let accessor = |name: &str| {
        let i = prim["attributes"][name].as_u64().unwrap() as usize;
        &json["accessors"][i]
    };
    let data = |a: &serde_json::Value| {
        let view = &json["bufferViews"][a["bufferView"].as_u64().unwrap() as usize];
        view["byteOffset"].as_u64().unwrap() as usize
    };
    let nv = mesh.positions.len();
    let pos = accessor("POSITION");
    assert_eq!(pos["count"].as_u64().unwrap() as usize, nv);
    let at = data(pos);
    for k in 0..3 {
        let vals: Vec<f32> = (0..nv).map(|v| f32_at(bin, at + 12 * v + 4 * k)).collect();
        for (v, x) in vals.iter().enumerate() {
            assert!((*x as f64 - 1e-3 * mesh.positions[v][k]).abs() < 1e-9);
        }
        let lo = vals.iter().cloned().fold(f32::INFINITY, f32::min);
        let hi = vals.iter().cloned().fold(f32::NEG_INFINITY, f32::max);
        assert_eq!(pos["min"][k].as_f64().unwrap() as f32, lo);
        assert_eq!(pos["max"][k].as_f64().unwrap() as f32, hi);
    }
    let idx = &json["accessors"][prim["indices"].as_u64().unwrap() as usize];
    assert_eq!(
        idx["count"].as_u64().unwrap() as usize,
        3 * mesh.faces.len()
    );
    let at = data(idx);
    for (f, t) in mesh.faces.iter().enumerate() {
        for (c, &k) in t.iter().enumerate() {
            assert_eq!(u32_at(bin, at + 4 * (3 * f + c)) as usize, k);
        }
    }
    let (nat, cat) = (data(accessor("NORMAL")), data(accessor("COLOR_0")));
    for v in 0..nv {
        let n: Vec<f32> = (0..3).map(|k| f32_at(bin, nat + 12 * v + 4 * k)).collect();
        assert!((n.iter().map(|x| x * x).sum::<f32>() - 1.0).abs() < 1e-5);
        // On a cylinder rolled about y the normal has no y part.
        assert!(n[1].abs() < 1e-5, "{n:?}");
    }
    // The first vertex sits on the lowest-density face, the last on the highest: dark and
    // bright ends of the colour map.
    let brightness = |v: usize| {
        (0..3)
            .map(|k| f32_at(bin, cat + 12 * v + 4 * k))
            .sum::<f32>()
    };
    assert!(brightness(nv - 1) > 3.0 * brightness(0));
    for v in 0..nv {
        for k in 0..3 {
            let c = f32_at(bin, cat + 12 * v + 4 * k);
            assert!((0.0..=1.0).contains(&c));
        }
    }
    // Deterministic bytes.
    assert_eq!(b, ribbonfab::report::gltf::glb(&mesh, "strip"));
}

/// Every `id` defined in `html`, with its count.
fn id_counts(html: &str) -> std::collections::BTreeMap<String, usize> {
    let mut out = std::collections::BTreeMap::new();
    for part in html.split(" id=\"").skip(1) {
        let id = part.split('"').next().unwrap().to_string();
        *out.entry(id).or_insert(0) += 1;
    }
    out
}

/// One report with two ribbons' charts, shapes and 3-D views defines every id once, and every
/// `url(#...)` points at an id of the page.
#[test]
fn report_page_ids_are_unique() {
    use ribbonfab::report::html::page_with_views;
    use ribbonfab::report::view3d::{html, Field, View};
    let mesh = rolled_strip(0.2, 5, 7);
    let pts = vec![Point {
        kappa_w: 1.0,
        rtk2: 0.03,
        lambda: Some(1.05),
        regime: Some(Regime::Intermediate),
        label: "a".into(),
    }];
    let cal = Calibration { k: 0.1, band: 2.0 };
    let shape = shape_svg(
        &ShapeView {
            positions_mm: &mesh.positions,
            faces: &mesh.faces,
            face_value: &mesh.bending_density,
            value_label: "bending",
        },
        "s",
    );
    let fields = [Field {
        label: "bending",
        face_value: &mesh.bending_density,
    }];
    let sections: Vec<Section> = (0..2)
        .map(|i| Section {
            heading: format!("ribbon {i}"),
            rows: vec![],
            figures: vec![
                shape.clone(),
                lambda_chart(&pts, &[]),
                phase_chart(&cal, &pts),
            ],
            notes: vec![],
        })
        .collect();
    let views: Vec<Option<String>> = (0..2)
        .map(|i| {
            Some(html(
                &View {
                    positions_mm: &mesh.positions,
                    flat_mm: &mesh.positions,
                    faces: &mesh.faces,
                    fields: &fields,
                },
                i,
            ))
        })
        .collect();
    let page = page_with_views("r", &sections, &views);
    let ids = id_counts(&page);
    assert!(ids.len() >= 6, "{ids:?}");
    for (id, n) in &ids {
        assert_eq!(*n, 1, "id {id} defined {n} times");
    }
    for part in page.split("url(#").skip(1) {
        let id = part.split(')').next().unwrap();
        assert!(ids.contains_key(id), "url(#{id}) has no target");
    }
    assert!(page.contains("id=\"shape3d-canvas-0\"") && page.contains("<script>"));
}

/// The phase diagram's legend covers no plotted point: every marker centre lies outside the
/// legend's card, and the card lies outside the plotting area.
#[test]
fn phase_legend_covers_no_point() {
    let cal = Calibration { k: 0.1, band: 2.0 };
    // Points all over the plane, corners included.
    let mut pts = Vec::new();
    for &kw in &[0.06, 0.3, 1.0, 3.0, 12.0] {
        for &x in &[2e-4, 1e-2, 0.3, 5.0, 60.0] {
            pts.push(Point {
                kappa_w: kw,
                rtk2: x,
                lambda: None,
                regime: Some(Regime::Toroidal),
                label: String::new(),
            });
        }
    }
    let svg = phase_chart(&cal, &pts);
    let doc = roxmltree::Document::parse(&svg).unwrap();
    let num = |n: &roxmltree::Node, a: &str| -> f64 { n.attribute(a).unwrap().parse().unwrap() };
    let card = doc
        .descendants()
        .find(|n| {
            n.tag_name().name() == "rect"
                && n.attribute("fill") == Some("white")
                && n.attribute("fill-opacity").is_some()
        })
        .expect("a legend card");
    let (x0, y0) = (num(&card, "x"), num(&card, "y"));
    let (x1, y1) = (x0 + num(&card, "width"), y0 + num(&card, "height"));
    let clip = doc
        .descendants()
        .find(|n| n.tag_name().name() == "clipPath")
        .unwrap()
        .first_element_child()
        .unwrap();
    let plot_top = num(&clip, "y");
    assert!(
        y1 <= plot_top,
        "legend card [{y0}, {y1}] reaches into the plot (top {plot_top})"
    );
    let markers: Vec<(f64, f64)> = doc
        .descendants()
        .filter(|n| n.tag_name().name() == "circle")
        .filter(|n| n.attribute("cy").unwrap().parse::<f64>().unwrap() > y1)
        .map(|n| (num(&n, "cx"), num(&n, "cy")))
        .collect();
    assert_eq!(markers.len(), pts.len());
    for (a, b) in markers {
        assert!(
            !(a > x0 && a < x1 && b > y0 && b < y1),
            "point ({a}, {b}) under the legend"
        );
    }
    // The model shading is named as the model.
    assert!(svg.contains("model: faceted") && svg.contains("model: toroidal"));
}

/// Table numbers as people write them.
#[test]
fn numbers_are_written_plainly() {
    use ribbonfab::report::number::num;
    assert_eq!(num(1.2337, 3), "1.23");
    assert_eq!(num(1.2337, 4), "1.234");
    assert_eq!(num(0.012345, 3), "0.0123");
    assert_eq!(num(12345.0, 3), "12300");
    assert_eq!(num(12345.0, 5), "12345");
    assert_eq!(num(9.9996, 4), "10.00");
    assert_eq!(num(-2.5e-6, 3), "-2.50×10⁻⁶");
    assert_eq!(num(3.0e7, 2), "3.0×10⁷");
    assert_eq!(num(0.0, 3), "0");
}

/// With the reference geometry, the third panel is the cross-section at mid-length: curved
/// for a rolled strip (its stated curvature is the roll's), straight for a flat one.
#[test]
fn shape_cross_section_shows_the_roll() {
    use ribbonfab::report::shape::{shape_svg_with, Reference};
    let sagitta = |k: f64| {
        let mesh = rolled_strip(k, 9, 7);
        let flat: Vec<[f64; 3]> = mesh.coords.iter().map(|c| [c[0], c[1], 0.0]).collect();
        let svg = shape_svg_with(
            &ShapeView {
                positions_mm: &mesh.positions,
                faces: &mesh.faces,
                face_value: &mesh.bending_density,
                value_label: "bending",
            },
            Some(&Reference {
                coords: &mesh.coords,
                flat_mm: &flat,
            }),
            "t",
        );
        let doc = roxmltree::Document::parse(&svg).unwrap();
        assert_eq!(
            doc.descendants()
                .filter(|n| n.tag_name().name() == "polygon")
                .count(),
            2 * mesh.faces.len(),
            "two face views"
        );
        let texts: Vec<String> = doc
            .descendants()
            .filter_map(|n| n.text())
            .map(str::to_string)
            .collect();
        let stated = texts
            .iter()
            .find_map(|t| t.split("curvature ").nth(1))
            .and_then(|t| t.split(' ').next())
            .map(|t| t.parse::<f64>().unwrap())
            .expect("the cross-section states its curvature");
        // The last solid polyline is the cross-section: its largest distance from its chord.
        let line = doc
            .descendants()
            .rfind(|n| n.tag_name().name() == "polyline" && n.attribute("stroke") == Some("black"))
            .unwrap();
        let p: Vec<(f64, f64)> = line
            .attribute("points")
            .unwrap()
            .split(' ')
            .map(|q| {
                let (a, b) = q.split_once(',').unwrap();
                (a.parse().unwrap(), b.parse().unwrap())
            })
            .collect();
        assert_eq!(p.len(), 9);
        let (a, b) = (p[0], p[p.len() - 1]);
        let len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
        let dev = p
            .iter()
            .map(|q| ((b.0 - a.0) * (a.1 - q.1) - (a.0 - q.0) * (b.1 - a.1)).abs() / len)
            .fold(0.0, f64::max);
        (dev / len, stated)
    };
    let (bent, k) = sagitta(0.2);
    let (flat, k0) = sagitta(0.0);
    // Chord 2/k sin(kw/2) and sagitta (1 - cos(kw/2))/k at w = 10: ratio 0.2664 / 1.0.
    assert!(bent > 0.2 && bent < 0.33, "{bent}");
    assert!(flat < 1e-3, "{flat}");
    assert!((k - 0.2).abs() < 0.01, "{k}");
    assert!(k0.abs() < 1e-9);
}
