//! The latex route's laser files, read back with an XML parser (SVG) and the `dxf` crate's
//! reader (DXF): slit geometry, the kerf-compensated ribbon, layers, colours, physical size,
//! the SVG/DXF mirror, registration marks, the pre-stretch physics, validation, determinism
//! and the golden files.

use crate::common;
use ribbonfab::commands::{self, Context};
use ribbonfab::cut::{self, Plan};
use ribbonfab::profile::ProfileSet;
use ribbonfab::spec::Spec;
use ribbonfab::theory::timoshenko::{Bilayer, Ply};
use ribbonfab::Error;
use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

const TOL_MM: f64 = 1e-6;

fn example_path() -> PathBuf {
    common::root().join("examples/latex-half-ring.toml")
}

fn ring_path() -> PathBuf {
    common::root().join("tests/golden/latex-ring/spec.toml")
}

fn plan_file(path: &Path) -> Plan {
    let (spec, _) = Spec::load(path).unwrap();
    cut::plan(&spec, &ProfileSet::bundled()).unwrap()
}

fn plan_text(text: &str) -> Result<Plan, Error> {
    let spec = Spec::parse(text)?;
    cut::plan(&spec, &ProfileSet::bundled())
}

fn files(plan: &Plan) -> BTreeMap<&'static str, String> {
    cut::render_files(plan).into_iter().collect()
}

// ---------------------------------------------------------------- SVG reading

#[derive(Debug, Clone)]
struct SvgEl {
    tag: String,
    attrs: BTreeMap<String, String>,
}

impl SvgEl {
    fn f(&self, k: &str) -> f64 {
        self.attrs[k].parse().unwrap()
    }
}

#[derive(Debug)]
struct Svg {
    width: String,
    height: String,
    view_box: Vec<f64>,
    groups: Vec<(String, Vec<SvgEl>)>,
}

fn parse_svg(text: &str) -> Svg {
    let doc = roxmltree::Document::parse(text).unwrap();
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "svg");
    assert_eq!(
        root.tag_name().namespace(),
        Some("http://www.w3.org/2000/svg")
    );
    let mut groups = Vec::new();
    for g in root.children().filter(|n| n.is_element()) {
        assert_eq!(g.tag_name().name(), "g", "only groups at the top level");
        let els = g
            .children()
            .filter(|n| n.is_element())
            .map(|n| SvgEl {
                tag: n.tag_name().name().to_string(),
                attrs: n
                    .attributes()
                    .map(|a| (a.name().to_string(), a.value().to_string()))
                    .collect(),
            })
            .collect();
        groups.push((g.attribute("id").unwrap().to_string(), els));
    }
    Svg {
        width: root.attribute("width").unwrap().into(),
        height: root.attribute("height").unwrap().into(),
        view_box: root
            .attribute("viewBox")
            .unwrap()
            .split_whitespace()
            .map(|v| v.parse().unwrap())
            .collect(),
        groups,
    }
}

fn group<'a>(svg: &'a Svg, id: &str) -> &'a [SvgEl] {
    &svg.groups.iter().find(|(g, _)| g == id).unwrap().1
}

/// SVG user units (y down from the top-left corner) to sheet mm (y up from the centre).
fn from_svg(x: f64, y: f64, size: f64) -> (f64, f64) {
    (x - 0.5 * size, 0.5 * size - y)
}

/// A line element's endpoints in sheet coordinates.
fn svg_line(e: &SvgEl, size: f64) -> [(f64, f64); 2] {
    assert_eq!(e.tag, "line");
    [
        from_svg(e.f("x1"), e.f("y1"), size),
        from_svg(e.f("x2"), e.f("y2"), size),
    ]
}

/// One path command: letter and numbers.
fn path_commands(d: &str) -> Vec<(char, Vec<f64>)> {
    let mut out: Vec<(char, Vec<f64>)> = Vec::new();
    for tok in d.split_whitespace() {
        match tok.chars().next().unwrap() {
            c if c.is_ascii_alphabetic() => out.push((c, Vec::new())),
            _ => out.last_mut().unwrap().1.push(tok.parse().unwrap()),
        }
    }
    out
}

// ---------------------------------------------------------------- DXF reading

#[derive(Debug, Clone, PartialEq)]
enum Ent {
    Line([(f64, f64); 2]),
    /// centre, radius, start and end angle in degrees.
    Arc((f64, f64), f64, f64, f64),
    Circle((f64, f64), f64),
}

fn load_dxf(text: &str, tag: &str) -> dxf::Drawing {
    let dir = common::tempdir(tag);
    let p = dir.join("f.dxf");
    std::fs::write(&p, text).unwrap();
    dxf::Drawing::load_file(&p).unwrap()
}

/// Entities per layer, in file order, in sheet coordinates.
fn dxf_entities(d: &dxf::Drawing, size: f64) -> BTreeMap<String, Vec<Ent>> {
    let h = 0.5 * size;
    let mut out: BTreeMap<String, Vec<Ent>> = BTreeMap::new();
    for e in d.entities() {
        assert!(e.common.color.is_by_layer(), "colour must be BYLAYER");
        let ent = match &e.specific {
            dxf::entities::EntityType::Line(l) => {
                assert!(l.p1.z.abs() < TOL_MM && l.p2.z.abs() < TOL_MM);
                Ent::Line([(l.p1.x - h, l.p1.y - h), (l.p2.x - h, l.p2.y - h)])
            }
            dxf::entities::EntityType::Arc(a) => Ent::Arc(
                (a.center.x - h, a.center.y - h),
                a.radius,
                a.start_angle,
                a.end_angle,
            ),
            dxf::entities::EntityType::Circle(c) => {
                Ent::Circle((c.center.x - h, c.center.y - h), c.radius)
            }
            other => panic!("unexpected entity {other:?}"),
        };
        out.entry(e.common.layer.clone()).or_default().push(ent);
    }
    out
}

fn radius(p: (f64, f64)) -> f64 {
    p.0.hypot(p.1)
}

fn close(a: (f64, f64), b: (f64, f64)) -> bool {
    (a.0 - b.0).abs() < TOL_MM && (a.1 - b.1).abs() < TOL_MM
}

// ---------------------------------------------------------------- slits

/// Check the slits of a plan's strips.svg and return their angles (rad, in file order).
fn check_slits(plan: &Plan, svg_text: &str) -> Vec<f64> {
    let svg = parse_svg(svg_text);
    let s = plan.sheet_size_mm;
    let cut_els = group(&svg, "cut");
    let mut angles = Vec::new();
    let mut seen = std::collections::BTreeSet::new();
    let mut prev_end: Option<(f64, f64)> = None;
    for e in cut_els {
        let [a, b] = svg_line(e, s);
        let (ra, rb) = (radius(a), radius(b));
        let (lo, hi) = if ra < rb { (a, b) } else { (b, a) };
        assert!((radius(lo) - plan.r_min_mm).abs() < TOL_MM, "{lo:?}");
        assert!((radius(hi) - plan.r_max_mm).abs() < TOL_MM, "{hi:?}");
        // Radial: the inner end within 1e-6 mm of the ray from the centre through the outer.
        let cross = lo.0 * hi.1 - lo.1 * hi.0;
        let dot = lo.0 * hi.0 + lo.1 * hi.1;
        assert!(
            cross.abs() / radius(hi) < TOL_MM && dot > 0.0,
            "{lo:?} {hi:?}"
        );
        // Short travel: each slit starts near where the last one ended.
        if let Some(p) = prev_end {
            let travel = ((a.0 - p.0).powi(2) + (a.1 - p.1).powi(2)).sqrt();
            assert!(
                travel <= plan.r_max_mm * plan.pitch_rad * 1.0001,
                "{travel}"
            );
        }
        prev_end = Some(b);
        let key = (
            (lo.0 * 1e4).round() as i64,
            (lo.1 * 1e4).round() as i64,
            (hi.0 * 1e4).round() as i64,
            (hi.1 * 1e4).round() as i64,
        );
        assert!(seen.insert(key), "duplicate slit {lo:?} {hi:?}");
        angles.push(lo.1.atan2(lo.0));
    }
    angles
}

#[test]
fn half_ring_slits_are_radial_every_pitch_in_angular_order() {
    let plan = plan_file(&example_path());
    let f = files(&plan);
    let angles = check_slits(&plan, &f["strips.svg"]);
    // The example: opening 180 deg, pitch 2 deg; the slits cover the arc and one pitch
    // beyond each end: span 184 deg, round(184 / 2) + 1 slits for an open fan.
    assert_eq!(plan.slit_span_rad.to_degrees().round(), 184.0);
    assert_eq!(angles.len(), (184.0f64 / 2.0).round() as usize + 1);
    let step = 2.0f64.to_radians();
    let first = (90.0f64 - 92.0).to_radians();
    for (i, a) in angles.iter().enumerate() {
        let want = first + i as f64 * step;
        let d = (a - want + PI).rem_euclid(2.0 * PI) - PI;
        assert!(d.abs() < 1e-9, "slit {i} at {a} rad, want {want}");
    }
    // The band is the spec's.
    assert_eq!((plan.r_min_mm, plan.r_max_mm), (50.0, 70.0));
}

#[test]
fn ring_slits_go_all_round_without_a_seam() {
    let plan = plan_file(&ring_path());
    assert!(plan.slits_closed);
    let f = files(&plan);
    let angles = check_slits(&plan, &f["strips.svg"]);
    // A closed fan: round(360 / dtheta) slits, no extra one at the seam.
    assert_eq!(
        angles.len(),
        (2.0 * PI / plan.pitch_rad).round() as usize,
        "pitch {}",
        plan.pitch_rad
    );
    for i in 0..angles.len() {
        let next = angles[(i + 1) % angles.len()];
        let gap = (next - angles[i]).rem_euclid(2.0 * PI);
        assert!(
            (gap - plan.pitch_rad).abs() < 1e-9,
            "gap {gap} after slit {i}"
        );
    }
    // The default pitch leaves strips wider than the laser's minimum feature at r_min.
    let strip = plan.r_min_mm * plan.pitch_rad - plan.laser.kerf_mm;
    assert!(strip >= plan.laser.min_feature_mm, "{strip}");
    // Default band: half a width (3 mm) outside the kerf-compensated ribbon edges.
    let k = plan.laser.kerf_mm;
    assert!((plan.r_min_mm - (77.0 - 0.5 * k - 3.0)).abs() < 1e-12);
    assert!((plan.r_max_mm - (83.0 + 0.5 * k + 3.0)).abs() < 1e-12);
}

#[test]
fn an_arc_whose_slit_fan_would_overlap_itself_gets_slits_all_round() {
    let plan = plan_text(
        "[ribbon]\nmid_radius_mm = 60\nwidth_mm = 10\nopening_deg = 358\nkappa_per_mm = 0.1\n[cut]\nstrip_pitch_deg = 2.0\n",
    )
    .unwrap();
    assert!(plan.slits_closed);
    assert_eq!(plan.slit_count, 180);
}

// ---------------------------------------------------------------- ribbon outline

#[test]
fn half_ring_outline_is_closed_and_kerf_compensated() {
    let plan = plan_file(&example_path());
    let k = plan.laser.kerf_mm;
    assert!(k > 0.0);
    let (ri, ro) = (55.0 - 0.5 * k, 65.0 + 0.5 * k);
    let f = files(&plan);
    let d = load_dxf(&f["ribbon.dxf"], "outline");
    let by_layer = dxf_entities(&d, plan.sheet_size_mm);
    let cut_ents = &by_layer["CUT"];
    assert_eq!(cut_ents.len(), 4, "{cut_ents:?}");
    let mut arcs = Vec::new();
    let mut ends = Vec::new();
    for e in cut_ents {
        match *e {
            Ent::Arc(c, r, a0, a1) => {
                assert!(close(c, (0.0, 0.0)));
                arcs.push((r, a0, a1));
            }
            Ent::Line(l) => {
                // The half ring's ends lie on the x axis (arc centred on +y); moved k/2
                // away from the part, the end lines run at y = -k/2 from Ri to Ro.
                for p in l {
                    assert!((p.1 + 0.5 * k).abs() < TOL_MM, "{p:?}");
                }
                let mut rs = [radius(l[0]), radius(l[1])];
                rs.sort_by(f64::total_cmp);
                assert!((rs[0] - ri).abs() < TOL_MM && (rs[1] - ro).abs() < TOL_MM);
                ends.push(l);
            }
            Ent::Circle(..) => panic!("no circle on an arc's outline"),
        }
    }
    assert_eq!((arcs.len(), ends.len()), (2, 2));
    arcs.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (&(r, a0, a1), want_r) in arcs.iter().zip([ri, ro]) {
        assert!((r - want_r).abs() < TOL_MM, "{r}");
        // Angular extent: 180 deg plus asin(k / 2r) beyond each end.
        let ext = (0.5 * k / r).asin().to_degrees();
        let a0 = if a0 > 180.0 { a0 - 360.0 } else { a0 };
        assert!((a0 + ext).abs() < 1e-6, "start {a0}");
        assert!((a1 - (180.0 + ext)).abs() < 1e-6, "end {a1}");
    }
    // Closed: every endpoint is shared by exactly two entities.
    let mut pts: Vec<(f64, f64)> = Vec::new();
    for e in cut_ents {
        match *e {
            Ent::Line(l) => pts.extend(l),
            Ent::Arc(_, r, a0, a1) => {
                let p = |a: f64| (r * a.to_radians().cos(), r * a.to_radians().sin());
                pts.push(p(a0));
                pts.push(p(a1));
            }
            _ => {}
        }
    }
    for p in &pts {
        assert_eq!(pts.iter().filter(|q| close(*p, **q)).count(), 2, "{p:?}");
    }

    // The SVG draws the same loop as one path.
    let svg = parse_svg(&f["ribbon.svg"]);
    let cut_els = group(&svg, "cut");
    assert_eq!(cut_els.len(), 1);
    assert_eq!(cut_els[0].tag, "path");
    let cmds = path_commands(&cut_els[0].attrs["d"]);
    let letters: String = cmds.iter().map(|c| c.0).collect();
    assert_eq!(letters, "MALALZ");
    let s = plan.sheet_size_mm;
    let start = from_svg(cmds[0].1[0], cmds[0].1[1], s);
    assert!((radius(start) - ri).abs() < TOL_MM);
    for (i, want_r) in [(1, ri), (3, ro)] {
        let a = &cmds[i].1;
        assert!((a[0] - want_r).abs() < TOL_MM && (a[1] - want_r).abs() < TOL_MM);
        // Both arcs are longer than half a turn (180 deg plus the kerf extension).
        assert_eq!(a[3], 1.0);
        let end = from_svg(a[5], a[6], s);
        assert!((radius(end) - want_r).abs() < TOL_MM);
    }
    // Inner arc counter-clockwise on the sheet (sweep 0 once y is mirrored), outer back.
    assert_eq!((cmds[1].1[4], cmds[3].1[4]), (0.0, 1.0));
    let last = from_svg(cmds[4].1[0], cmds[4].1[1], s);
    assert!(close(last, start));
}

#[test]
fn ring_ribbon_is_two_circles_inner_first() {
    let plan = plan_file(&ring_path());
    let k = plan.laser.kerf_mm;
    let f = files(&plan);
    let d = load_dxf(&f["ribbon.dxf"], "ringoutline");
    let by_layer = dxf_entities(&d, plan.sheet_size_mm);
    let want = [77.0 - 0.5 * k, 83.0 + 0.5 * k];
    let got: Vec<f64> = by_layer["CUT"]
        .iter()
        .map(|e| match *e {
            Ent::Circle(c, r) => {
                assert!(close(c, (0.0, 0.0)));
                r
            }
            ref o => panic!("{o:?}"),
        })
        .collect();
    assert_eq!(got.len(), 2);
    for (g, w) in got.iter().zip(want) {
        assert!((g - w).abs() < TOL_MM, "{g} vs {w}");
    }
    let svg = parse_svg(&f["ribbon.svg"]);
    let radii: Vec<f64> = group(&svg, "cut").iter().map(|e| e.f("r")).collect();
    assert_eq!(radii.len(), 2);
    assert!((radii[0] - want[0]).abs() < TOL_MM && (radii[1] - want[1]).abs() < TOL_MM);
}

#[test]
fn zero_kerf_cuts_on_the_ribbon_edges() {
    let dir = common::tempdir("zerokerf");
    std::fs::create_dir_all(dir.join("lasers")).unwrap();
    std::fs::write(
        dir.join("lasers/nokerf.toml"),
        "name = \"no kerf\"\nbed_x_mm = 600.0\nbed_y_mm = 400.0\nkerf_mm = 0.0\nmin_feature_mm = 0.3\nhairline_mm = 0.02\ncut_colour = \"#FF0000\"\nscore_colour = \"#0000FF\"\n",
    )
    .unwrap();
    let text = std::fs::read_to_string(example_path())
        .unwrap()
        .replace("laser = \"generic\"", "laser = \"nokerf\"");
    let spec = Spec::parse(&text).unwrap();
    let plan = cut::plan(&spec, &ProfileSet::new(Some(&dir), None)).unwrap();
    let f = files(&plan);
    let by_layer = dxf_entities(&load_dxf(&f["ribbon.dxf"], "zk"), plan.sheet_size_mm);
    for e in &by_layer["CUT"] {
        match *e {
            Ent::Arc(_, r, a0, a1) => {
                assert!((r - 55.0).abs() < TOL_MM || (r - 65.0).abs() < TOL_MM);
                let a0 = if a0 > 180.0 { a0 - 360.0 } else { a0 };
                assert!(a0.abs() < 1e-9 && (a1 - 180.0).abs() < 1e-9);
            }
            Ent::Line(l) => assert!(l[0].1.abs() < TOL_MM && l[1].1.abs() < TOL_MM),
            _ => panic!(),
        }
    }
    let svg = parse_svg(&f["ribbon.svg"]);
    assert_eq!(group(&svg, "cut")[0].attrs["stroke-width"], "0.02");
}

// ---------------------------------------------------------------- formats

#[test]
fn files_have_layers_colours_and_physical_size() {
    for path in [example_path(), ring_path()] {
        let plan = plan_file(&path);
        let s = plan.sheet_size_mm;
        assert!((s - 2.0 * (plan.frame_radius_mm + 5.0)).abs() < 1e-12);
        let f = files(&plan);
        for job in ["strips", "ribbon"] {
            let svg = parse_svg(&f[format!("{job}.svg").as_str()]);
            assert_eq!(svg.width, format!("{s}mm"));
            assert_eq!(svg.height, format!("{s}mm"));
            assert_eq!(svg.view_box, vec![0.0, 0.0, s, s]);
            let ids: Vec<&str> = svg.groups.iter().map(|g| g.0.as_str()).collect();
            assert_eq!(ids, ["score", "cut"]);
            for (id, els) in &svg.groups {
                let colour = if id == "cut" { "#FF0000" } else { "#0000FF" };
                assert!(!els.is_empty());
                for e in els {
                    assert_eq!(e.attrs["stroke"], colour);
                    assert_eq!(e.attrs["fill"], "none");
                    let w = e.f("stroke-width");
                    assert!((0.01..=0.025).contains(&w), "{w}");
                }
            }

            let text = &f[format!("{job}.dxf").as_str()];
            assert!(!text.contains("LWPOLYLINE") && !text.contains("AcDb"));
            let d = load_dxf(text, job);
            assert_eq!(d.header.version, dxf::enums::AcadVersion::R12);
            let layers: BTreeMap<String, Option<u8>> = d
                .layers()
                .map(|l| (l.name.clone(), l.color.index()))
                .collect();
            assert_eq!(layers.get("CUT"), Some(&Some(1)));
            assert_eq!(layers.get("SCORE"), Some(&Some(5)));
            let by_layer = dxf_entities(&d, s);
            assert_eq!(
                by_layer.keys().map(String::as_str).collect::<Vec<_>>(),
                ["CUT", "SCORE"]
            );
            // The reader kept every entity the file holds.
            let written = text.matches("  0\r\nLINE\r\n").count()
                + text.matches("  0\r\nARC\r\n").count()
                + text.matches("  0\r\nCIRCLE\r\n").count();
            assert_eq!(by_layer.values().map(Vec::len).sum::<usize>(), written);
            // No segment is cut twice, on any layer.
            let all: Vec<&Ent> = by_layer.values().flatten().collect();
            for (i, a) in all.iter().enumerate() {
                for b in &all[i + 1..] {
                    assert!(!same_entity(a, b), "{job}: {a:?} twice");
                }
            }
            // Everything inside the sheet.
            for ents in by_layer.values() {
                for e in ents {
                    let reach = match *e {
                        Ent::Line(l) => radius(l[0]).max(radius(l[1])),
                        Ent::Arc(c, r, ..) | Ent::Circle(c, r) => radius(c) + r,
                    };
                    assert!(reach <= 0.5 * s - 5.0 + TOL_MM, "{e:?}");
                }
            }
        }
    }
}

/// Every SVG shape as sheet-coordinate entities (paths split into their edges).
fn svg_entities(svg: &Svg, size: f64) -> BTreeMap<String, Vec<Ent>> {
    let mut out = BTreeMap::new();
    for (id, els) in &svg.groups {
        let layer = id.to_uppercase();
        let mut v = Vec::new();
        for e in els {
            match e.tag.as_str() {
                "line" => v.push(Ent::Line(svg_line(e, size))),
                "circle" => v.push(Ent::Circle(from_svg(e.f("cx"), e.f("cy"), size), e.f("r"))),
                "path" => {
                    let mut cur = (0.0, 0.0);
                    for (c, a) in path_commands(&e.attrs["d"]) {
                        match c {
                            'M' => cur = from_svg(a[0], a[1], size),
                            'L' => {
                                let p = from_svg(a[0], a[1], size);
                                v.push(Ent::Line([cur, p]));
                                cur = p;
                            }
                            'A' => {
                                let p = from_svg(a[5], a[6], size);
                                // Sheet-frame CCW arc from `from` to `to`.
                                let (from, to) = if a[4] == 0.0 { (cur, p) } else { (p, cur) };
                                let ang =
                                    |q: (f64, f64)| q.1.atan2(q.0).to_degrees().rem_euclid(360.0);
                                v.push(Ent::Arc((0.0, 0.0), a[0], ang(from), ang(to)));
                                cur = p;
                            }
                            'Z' => {}
                            o => panic!("path command {o}"),
                        }
                    }
                }
                o => panic!("element {o}"),
            }
        }
        out.insert(layer, v);
    }
    out
}

fn same_entity(a: &Ent, b: &Ent) -> bool {
    let deg_close = |x: f64, y: f64| ((x - y + 180.0).rem_euclid(360.0) - 180.0).abs() < 1e-6;
    match (a, b) {
        (Ent::Line(p), Ent::Line(q)) => {
            (close(p[0], q[0]) && close(p[1], q[1])) || (close(p[0], q[1]) && close(p[1], q[0]))
        }
        (Ent::Circle(c, r), Ent::Circle(d, s)) => close(*c, *d) && (r - s).abs() < TOL_MM,
        (Ent::Arc(c, r, a0, a1), Ent::Arc(d, s, b0, b1)) => {
            close(*c, *d) && (r - s).abs() < TOL_MM && deg_close(*a0, *b0) && deg_close(*a1, *b1)
        }
        _ => false,
    }
}

#[test]
fn svg_and_dxf_show_the_same_part_the_same_way_round() {
    for path in [example_path(), ring_path()] {
        let plan = plan_file(&path);
        let s = plan.sheet_size_mm;
        let f = files(&plan);
        for job in ["strips", "ribbon"] {
            let from_svg = svg_entities(&parse_svg(&f[format!("{job}.svg").as_str()]), s);
            let from_dxf = dxf_entities(&load_dxf(&f[format!("{job}.dxf").as_str()], job), s);
            assert_eq!(
                from_svg.keys().collect::<Vec<_>>(),
                from_dxf.keys().collect::<Vec<_>>()
            );
            for (layer, svg_ents) in &from_svg {
                let dxf_ents = &from_dxf[layer];
                assert_eq!(svg_ents.len(), dxf_ents.len(), "{job} {layer}");
                // Same shapes in the same order.
                for (a, b) in svg_ents.iter().zip(dxf_ents) {
                    assert!(same_entity(a, b), "{job} {layer}: {a:?} vs {b:?}");
                }
            }
        }
    }
}

#[test]
fn registration_marks_match_on_both_sheets_and_show_a_flip() {
    let plan = plan_file(&example_path());
    let s = plan.sheet_size_mm;
    let f = files(&plan);
    let strips = dxf_entities(&load_dxf(&f["strips.dxf"], "m1"), s);
    let ribbon = dxf_entities(&load_dxf(&f["ribbon.dxf"], "m2"), s);
    assert_eq!(strips["SCORE"], ribbon["SCORE"]);
    let marks = &strips["SCORE"];
    // The frame circle, last (outermost).
    assert_eq!(
        marks.last(),
        Some(&Ent::Circle((0.0, 0.0), plan.frame_radius_mm))
    );
    // A crosshair through the centre.
    let through_centre = marks
        .iter()
        .filter(|e| match e {
            Ent::Line([a, b]) => {
                (a.0 * b.1 - a.1 * b.0).abs() < TOL_MM && a.0 * b.0 + a.1 * b.1 < 0.0
            }
            _ => false,
        })
        .count();
    assert_eq!(through_centre, 2);
    // The marks are unchanged by no mirror and by no rotation but the identity.
    let lines: Vec<[(f64, f64); 2]> = marks
        .iter()
        .filter_map(|e| match e {
            Ent::Line(l) => Some(*l),
            _ => None,
        })
        .collect();
    let same_set = |t: &dyn Fn((f64, f64)) -> (f64, f64)| {
        lines.iter().all(|l| {
            let m = Ent::Line([t(l[0]), t(l[1])]);
            lines.iter().any(|q| same_entity(&m, &Ent::Line(*q)))
        })
    };
    assert!(same_set(&|p| p));
    assert!(
        !same_set(&|p| (p.0, -p.1)),
        "invariant under a flip about x"
    );
    assert!(
        !same_set(&|p| (-p.0, p.1)),
        "invariant under a flip about y"
    );
    for deg in [90.0f64, 180.0, 270.0, 2.0] {
        let (c, sn) = (deg.to_radians().cos(), deg.to_radians().sin());
        assert!(
            !same_set(&|p| (c * p.0 - sn * p.1, sn * p.0 + c * p.1)),
            "invariant under a {deg} deg rotation"
        );
    }
    // The marks keep clear of the stretched strips.
    for l in &lines {
        for p in l {
            let r = radius(*p);
            assert!(
                r < plan.r_min_mm || r > plan.r_max_mm + plan.displacement_mm(),
                "{p:?}"
            );
        }
    }
}

// ---------------------------------------------------------------- physics

/// kappa per unit mismatch of a two-layer beam, found by minimising the stretching
/// energy `sum_i E_i int (e0 + kappa z - e_i)^2 dz` over the axial strain e0 and kappa
/// (layer 1 with natural strain `de`, layer 2 with none): an independent check of the
/// closed-form Timoshenko gain.
fn gain_by_energy(b: &Bilayer) -> f64 {
    let (t1, e1, t2, e2) = (
        b.first.thickness_mm,
        b.first.young_mpa,
        b.second.thickness_mm,
        b.second.young_mpa,
    );
    // z from the bottom of layer 2 (0..t2), then layer 1 (t2..t2+t1).
    let moments = |e: f64, z0: f64, z1: f64| {
        (
            e * (z1 - z0),
            e * (z1 * z1 - z0 * z0) / 2.0,
            e * (z1.powi(3) - z0.powi(3)) / 3.0,
        )
    };
    let (a2, b2, c2) = moments(e2, 0.0, t2);
    let (a1, b1, c1) = moments(e1, t2, t2 + t1);
    let (a, bb, c) = (a1 + a2, b1 + b2, c1 + c2);
    // dU/de0 = 0: a e0 + bb kappa = a1 de; dU/dkappa = 0: bb e0 + c kappa = b1 de.
    let de = 1.0;
    let det = a * c - bb * bb;
    (a * b1 * de - bb * a1 * de) / det
}

#[test]
fn timoshenko_gain_matches_an_energy_minimisation() {
    for (t1, e1, t2, e2) in [
        (0.25, 1.5, 0.25, 1.5),
        (0.25, 1.5, 0.05, 1500.0),
        (0.1, 2.0, 0.3, 7.0),
    ] {
        let b = Bilayer {
            first: Ply {
                thickness_mm: t1,
                young_mpa: e1,
            },
            second: Ply {
                thickness_mm: t2,
                young_mpa: e2,
            },
        };
        let g = gain_by_energy(&b);
        assert!(
            (b.gain_per_mm().abs() / g.abs() - 1.0).abs() < 1e-9,
            "{} vs {g}",
            b.gain_per_mm()
        );
    }
}

#[test]
fn pre_stretch_gives_the_target_kappa_with_the_paper_strain_profile() {
    let plan = plan_file(&example_path());
    let (r_min, r_max, big_r, kappa) = (50.0f64, 70.0f64, 60.0f64, 0.157f64);
    // Two equal latex sheets 0.25 mm: Timoshenko with m = n = 1 gives kappa = 1.5 de / h.
    let eps_mid = kappa / (1.5 / 0.5);
    let eps0 = eps_mid * big_r * (r_max / r_min).ln() / (r_max - r_min);
    assert!((plan.eps0() / eps0 - 1.0).abs() < 1e-12, "{}", plan.eps0());
    assert!((plan.displacement_mm() - eps0 * (r_max - r_min)).abs() < 1e-12);
    assert!((plan.kappa_per_mm(big_r) / kappa - 1.0).abs() < 1e-12);
    // delta is the strain integrated along a strip (Simpson).
    let n = 2000;
    let h = (r_max - r_min) / n as f64;
    let eps = |r: f64| plan.curvature.profile.strain(r);
    let mut integral = eps(r_min) + eps(r_max);
    for i in 1..n {
        integral += if i % 2 == 1 { 4.0 } else { 2.0 } * eps(r_min + i as f64 * h);
    }
    integral *= h / 3.0;
    assert!(
        (integral - plan.displacement_mm()).abs() < 1e-10,
        "{integral}"
    );
    // Stretched, a strip element dr becomes (1 + eps(r)) dr: the outer end moves by delta.
    assert!((plan.stretched_radius_mm(r_min) - r_min).abs() < 1e-12);
    assert!((plan.stretched_radius_mm(r_max) - (r_max + plan.displacement_mm())).abs() < 1e-12);
    for r in [51.0, 60.0, 69.0] {
        let dr = 1e-4;
        let stretch =
            (plan.stretched_radius_mm(r + dr) - plan.stretched_radius_mm(r - dr)) / (2.0 * dr);
        assert!((stretch - (1.0 + eps(r))).abs() < 1e-8, "{stretch} at {r}");
    }
    // kappa(r) ~ 1/r: a finite-difference slope of -kappa / r.
    for r in [52.0, 60.0, 68.0] {
        let dr = 1e-4;
        let slope = (plan.kappa_per_mm(r + dr) - plan.kappa_per_mm(r - dr)) / (2.0 * dr);
        assert!((slope / (-plan.kappa_per_mm(r) / r) - 1.0).abs() < 1e-6);
    }
    // The variation across the ribbon depends on R and w only: R w / (R^2 - w^2/4).
    let w = 10.0;
    let want = big_r * w / (big_r * big_r - 0.25 * w * w);
    assert!((plan.kappa_variation() - want).abs() < 1e-12);
    let [ki, km, ko] = plan.kappa_across_per_mm();
    assert!((ki * 55.0 - km * 60.0).abs() < 1e-12 && (ko * 65.0 - km * 60.0).abs() < 1e-12);
    // ... which is why a tighter band does not reduce it.
    let tight = plan_text(
        &std::fs::read_to_string(example_path())
            .unwrap()
            .replace("r_min_mm = 50.0", "r_min_mm = 54.5")
            .replace("r_max_mm = 70.0", "r_max_mm = 65.5"),
    )
    .unwrap();
    assert!((tight.kappa_variation() - want).abs() < 1e-12);
    assert!(tight.eps0() < plan.eps0());
}

#[test]
fn the_cut_curvature_is_there_for_the_shell_solver() {
    let (spec, _) = Spec::load(&example_path()).unwrap();
    let k = cut::latex_curvature(&spec, &ProfileSet::bundled()).unwrap();
    let plan = plan_file(&example_path());
    for r in [55.0, 60.0, 65.0] {
        assert_eq!(k.kappa_per_mm(r), plan.kappa_per_mm(r));
    }
    // The stiff polypropylene sheet needs a larger stretch for the same kappa.
    let pp = plan_text(
        &std::fs::read_to_string(example_path())
            .unwrap()
            .replace("passive = \"latex\"", "passive = \"polypropylene\""),
    )
    .unwrap();
    assert!((pp.kappa_per_mm(60.0) / 0.157 - 1.0).abs() < 1e-12);
    assert!((pp.eps0() / plan.eps0() - 3.0 / pp.bilayer.gain_per_mm()).abs() < 1e-12);
}

#[test]
fn curvature_variation_warns_only_when_large() {
    let plan = plan_file(&example_path());
    assert!(plan.kappa_variation() > 0.05);
    assert!(
        plan.warnings.iter().any(|w| w.contains("varies by 16.8%")),
        "{:?}",
        plan.warnings
    );
    let slender = plan_text(
        "[ribbon]\nmid_radius_mm = 100\nwidth_mm = 2\nopening_deg = 90\nkappa_per_mm = 0.5\n[cut]\n",
    )
    .unwrap();
    assert!(slender.kappa_variation() < 0.03);
    assert!(slender.warnings.is_empty(), "{:?}", slender.warnings);
}

// ---------------------------------------------------------------- validation

fn example_with(from: &str, to: &str) -> String {
    let text = std::fs::read_to_string(example_path()).unwrap();
    assert!(text.contains(from), "{from}");
    text.replace(from, to)
}

#[test]
fn bad_cut_specs_are_refused_and_write_nothing() {
    let cases: &[(String, &str)] = &[
        // Slits too dense for the kerf at r_min.
        (
            example_with("strip_pitch_deg = 2.0", "strip_pitch_deg = 0.4"),
            "cut.strip_pitch_deg",
        ),
        (
            example_with("r_min_mm = 50.0", "r_min_mm = 70.0"),
            "cut.r_min_mm",
        ),
        (
            example_with("r_max_mm = 70.0", "r_max_mm = 45.0"),
            "cut.r_max_mm",
        ),
        // A ribbon wider than the slit band, on either side.
        (
            example_with("r_min_mm = 50.0", "r_min_mm = 55.0"),
            "cut.r_min_mm",
        ),
        (
            example_with("r_max_mm = 70.0", "r_max_mm = 64.0"),
            "cut.r_max_mm",
        ),
        (
            example_with("width_mm = 10.0", "width_mm = 30.0"),
            "ribbon.width_mm",
        ),
        // A sheet larger than the laser's bed, and a frame inside the strips.
        (
            example_with("frame_radius_mm = 90.0", "frame_radius_mm = 250.0"),
            "cut.frame_radius_mm",
        ),
        (
            example_with("frame_radius_mm = 90.0", "frame_radius_mm = 75.0"),
            "cut.frame_radius_mm",
        ),
        (
            example_with("mid_radius_mm = 60.0", "mid_radius_mm = 200.0")
                .replace("r_min_mm = 50.0\n", "")
                .replace("r_max_mm = 70.0\n", "")
                .replace("frame_radius_mm = 90.0\n", ""),
            "ribbon.mid_radius_mm",
        ),
        (
            example_with("r_max_mm = 70.0", "r_max_mm = 250.0")
                .replace("frame_radius_mm = 90.0\n", ""),
            "cut.r_max_mm",
        ),
        // A strain the latex cannot take.
        (
            example_with(
                "passive = \"latex\"",
                "passive = \"latex\"\nactive_thickness_mm = 5.0\npassive_thickness_mm = 5.0",
            ),
            "ribbon.kappa_per_mm",
        ),
        (
            example_with("passive = \"latex\"", "passive = \"pla\""),
            "cut.passive",
        ),
        (
            example_with("laser = \"generic\"", "laser = \"nosuch\""),
            "nosuch",
        ),
        (
            example_with(
                "frame_radius_mm = 90.0",
                "frame_radius_mm = 90.0\nkerf_mm = 1",
            ),
            "kerf_mm",
        ),
        (
            std::fs::read_to_string(example_path())
                .unwrap()
                .split("[cut]")
                .next()
                .unwrap()
                .to_string(),
            "missing `cut`",
        ),
    ];
    let ctx = Context {
        profiles_dir: None,
        quiet: true,
    };
    for (i, (text, key)) in cases.iter().enumerate() {
        let dir = common::tempdir(&format!("bad{i}"));
        let spec = dir.join("spec.toml");
        std::fs::write(&spec, text).unwrap();
        let out = dir.join("out");
        let err = commands::cut::run(&spec, Some(&out), &ctx)
            .map(|_| ())
            .expect_err(key);
        let msg = err.to_string();
        assert!(msg.contains(key), "case {i}: `{msg}` should name {key}");
        assert!(
            !out.exists() || std::fs::read_dir(&out).unwrap().next().is_none(),
            "case {i} wrote files"
        );
    }
}

// ---------------------------------------------------------------- CLI, determinism, golden

#[test]
fn cli_writes_four_files_and_reports_the_pre_stretch() {
    let dir = common::tempdir("cli");
    let out = dir.join("laser");
    let run = |o: &Path| {
        std::process::Command::new(common::bin())
            .args([
                "cut",
                example_path().to_str().unwrap(),
                "-o",
                o.to_str().unwrap(),
            ])
            .output()
            .unwrap()
    };
    let r = run(&out);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let stdout = String::from_utf8_lossy(&r.stdout);
    assert!(
        stdout.contains("eps0 = 0.05283") && stdout.contains("delta = 1.0565 mm"),
        "{stdout}"
    );
    assert!(String::from_utf8_lossy(&r.stderr).contains("varies by 16.8%"));
    let names = [
        "strips.svg",
        "strips.dxf",
        "ribbon.svg",
        "ribbon.dxf",
        "strips-preview.svg",
        "ribbon-preview.svg",
    ];
    let mut listed: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    listed.sort();
    let mut want: Vec<String> = names.iter().map(|s| s.to_string()).collect();
    want.sort();
    assert_eq!(listed, want);
    // Same spec, byte-identical files.
    let again = dir.join("again");
    assert!(run(&again).status.success());
    for n in names {
        assert_eq!(
            std::fs::read(out.join(n)).unwrap(),
            std::fs::read(again.join(n)).unwrap(),
            "{n}"
        );
    }
}

/// Compare two texts token by token, numbers within `tol`.
fn same_tokens(a: &str, b: &str, tol: f64) -> Result<(), String> {
    let split = |s: &str| -> Vec<String> {
        s.split(|c: char| c.is_whitespace() || c == '"' || c == '=' || c == '<' || c == '>')
            .filter(|t| !t.is_empty())
            .map(|t| t.trim_end_matches("mm").to_string())
            .collect()
    };
    let (ta, tb) = (split(a), split(b));
    if ta.len() != tb.len() {
        return Err(format!("{} tokens vs {}", ta.len(), tb.len()));
    }
    for (i, (x, y)) in ta.iter().zip(&tb).enumerate() {
        match (x.parse::<f64>(), y.parse::<f64>()) {
            (Ok(u), Ok(v)) if (u - v).abs() <= tol => {}
            (Ok(u), Ok(v)) => return Err(format!("token {i}: {u} vs {v}")),
            _ if x == y => {}
            _ => return Err(format!("token {i}: {x:?} vs {y:?}")),
        }
    }
    Ok(())
}

#[test]
fn golden_files_match_after_parsing() {
    let bless = std::env::var_os("RIBBONFAB_BLESS").is_some();
    for (path, name) in [
        (example_path(), "latex-half-ring"),
        (ring_path(), "latex-ring"),
    ] {
        let plan = plan_file(&path);
        let dir = common::root().join("tests/golden").join(name);
        for (file, text) in cut::render_files(&plan) {
            let g = dir.join(file);
            if bless {
                std::fs::create_dir_all(&dir).unwrap();
                std::fs::write(&g, &text).unwrap();
                continue;
            }
            let golden = std::fs::read_to_string(&g)
                .unwrap_or_else(|e| panic!("{}: {e} (RIBBONFAB_BLESS=1 writes it)", g.display()));
            // Structure through the parsers, numbers with a tolerance.
            if file.ends_with(".svg") {
                let (a, b) = (parse_svg(&text), parse_svg(&golden));
                assert_eq!(a.groups.len(), b.groups.len());
                for ((ia, ea), (ib, eb)) in a.groups.iter().zip(&b.groups) {
                    assert_eq!(ia, ib);
                    assert_eq!(ea.len(), eb.len(), "{name}/{file} group {ia}");
                }
            } else {
                let s = plan.sheet_size_mm;
                let a = dxf_entities(&load_dxf(&text, "ga"), s);
                let b = dxf_entities(&load_dxf(&golden, "gb"), s);
                assert_eq!(a.keys().collect::<Vec<_>>(), b.keys().collect::<Vec<_>>());
                for (layer, ents) in &a {
                    assert_eq!(ents.len(), b[layer].len(), "{name}/{file} {layer}");
                    for (x, y) in ents.iter().zip(&b[layer]) {
                        assert!(same_entity(x, y), "{name}/{file}: {x:?} vs {y:?}");
                    }
                }
            }
            if let Err(e) = same_tokens(&text, &golden, 1e-6) {
                panic!("{name}/{file} differs from the golden file: {e}");
            }
        }
    }
}

#[test]
fn a_grid_of_specs_plans_or_refuses_without_panicking() {
    let mut planned = 0;
    let mut refused = 0;
    for r in [3.0, 20.0, 60.0, 180.0] {
        for w_frac in [0.05, 0.3, 1.2] {
            let w = r * w_frac;
            for opening in ["opening_deg = 5", "opening_deg = 180", "closed = true"] {
                for band in ["", "r_min_mm = 0.5\n", "r_max_mm = 300\n"] {
                    for pitch in ["", "strip_pitch_deg = 0.05\n", "strip_pitch_deg = 45\n"] {
                        let text = format!(
                            "[ribbon]\nmid_radius_mm = {r}\nwidth_mm = {w}\n{opening}\nkappa_w = 1.0\n[cut]\n{band}{pitch}"
                        );
                        let plan = match plan_text(&text) {
                            Ok(p) => p,
                            Err(e) => {
                                assert!(!e.to_string().is_empty());
                                refused += 1;
                                continue;
                            }
                        };
                        planned += 1;
                        let f = files(&plan);
                        let angles = check_slits(&plan, &f["strips.svg"]);
                        assert_eq!(angles.len(), plan.slit_count, "{text}");
                        assert!(plan.min_strip_width_mm() >= plan.laser.min_feature_mm);
                        assert!(plan.sheet_size_mm <= 400.0);
                        assert!((plan.kappa_per_mm(r) * w - 1.0).abs() < 1e-9);
                    }
                }
            }
        }
    }
    // Both branches are exercised.
    assert!(
        planned > 20 && refused > 20,
        "{planned} planned, {refused} refused"
    );
}

// ---------------------------------------------------------------- previews

/// Each job's preview draws the cutting file's shapes with lines a screen shows (the cutting
/// file's hairline renders as nothing at 800 px), names the three registration marks, and
/// says which job, material, sheet and pre-stretch it is.
#[test]
fn previews_draw_the_jobs_visibly_and_label_them() {
    for path in [example_path(), ring_path()] {
        let (spec, _) = Spec::load(&path).unwrap();
        let plan = cut::plan(&spec, &ProfileSet::bundled()).unwrap();
        let cutting = files(&plan);
        for (name, text) in cut::preview_files(&plan, &spec.name) {
            let job = name.trim_end_matches("-preview.svg");
            let doc = roxmltree::Document::parse(&text).unwrap();
            let sheet = plan.sheet_size_mm;
            let strokes = |id: &str| -> Vec<f64> {
                let g = doc
                    .descendants()
                    .find(|n| n.attribute("id") == Some(id))
                    .unwrap_or_else(|| panic!("{name}: no group {id}"));
                g.children()
                    .filter(|n| n.is_element())
                    .map(|n| n.attribute("stroke-width").unwrap().parse().unwrap())
                    .collect()
            };
            let original = roxmltree::Document::parse(&cutting[&*format!("{job}.svg")]).unwrap();
            let count = |id: &str| {
                original
                    .descendants()
                    .find(|n| n.attribute("id") == Some(id))
                    .unwrap()
                    .children()
                    .filter(|n| n.is_element())
                    .count()
            };
            for op in ["cut", "score"] {
                let w = strokes(&format!("preview-{op}"));
                assert_eq!(w.len(), count(op), "{name}: every {op} shape is drawn");
                // At 800 px across the sheet, a line at least 1.5 px wide.
                assert!(
                    w.iter().all(|&w| w * 800.0 / sheet >= 1.5),
                    "{name} {op}: {w:?}"
                );
            }
            let words: String = doc
                .descendants()
                .filter(|n| n.is_text())
                .filter_map(|n| n.text())
                .collect::<Vec<_>>()
                .join(" | ");
            let delta = format!("delta = {:.3} mm", plan.displacement_mm());
            for want in [
                spec.name.as_str(),
                if job == "strips" {
                    "job 1 of 2"
                } else {
                    "job 2 of 2"
                },
                plan.active.name.as_str(),
                plan.passive.name.as_str(),
                &delta,
                "side up",
                "centre crosshair",
                "theta = 0 flag:",
                "frame circle",
                "cut through",
            ] {
                assert!(words.contains(want), "{name}: no {want:?} in {words}");
            }
            let size = format!("sheet {sheet} x {sheet} mm");
            assert!(words.contains(&size), "{name}: {words}");
        }
    }
}
