//! Every state, not one number: a prediction lists each distinct converged state it found,
//! lowest energy first, seeds further out where the lowest sits at the edge of those tried,
//! and a mesh too coarse for the ribbon's facets is refused before any solve.

use ribbonfab::commands::{self, Context};
use ribbonfab::predict::inputs;
use ribbonfab::profile::ProfileSet;
use ribbonfab::spec::Spec;
use serde_json::Value;
use std::f64::consts::PI;

/// A thin closed ring, t/w = 0.005 and kappa w = pi at w = 10 mm (the paper's faceted rings).
fn thin_ring(r_over_w: f64, triangles: usize) -> String {
    format!(
        "name = \"ring\"\n[ribbon]\nmid_radius_mm = {:?}\nwidth_mm = 10.0\nclosed = true\nthickness_mm = 0.05\nkappa_w = {PI:?}\npoisson = 0.5\n[solver]\ntarget_triangles = {triangles}\nmax_iterations = 400\n",
        10.0 * r_over_w
    )
}

fn ctx() -> Context {
    Context {
        profiles_dir: None,
        quiet: true,
    }
}

/// `predict --json` of a spec text, parsed back.
fn predict_json(tag: &str, text: &str) -> Value {
    let dir = crate::common::tempdir(tag);
    let path = dir.join("spec.toml");
    std::fs::write(&path, text).unwrap();
    let out = commands::predict::run_with(&path, None, true, &ctx()).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    serde_json::from_str(&out.summary[0]).unwrap()
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("{v} is not a number"))
}

#[test]
fn a_faceted_ring_lists_each_distinct_converged_state_lowest_first() {
    let r = predict_json("states-ring5", &thin_ring(5.0, 900));
    let states = r["states"].as_array().expect("states is an array");
    assert!(!states.is_empty());
    let total = |s: &Value| f(&s["energy"]["total"]);
    let u0 = total(&states[0]);
    // The top-level keys describe the lowest state.
    assert!(r["converged"].as_bool().unwrap());
    assert_eq!(f(&r["energy"]["total"]), u0);
    assert_eq!(r["facets"], states[0]["facets"]);
    assert_eq!(r["regime"], states[0]["regime"]);
    for (k, s) in states.iter().enumerate() {
        let e = &s["energy"];
        let parts = f(&e["stretching"]) + f(&e["bending"]);
        assert!((parts / total(s) - 1.0).abs() < 1e-12, "{s}");
        assert!((f(&s["gap_to_lowest"]) - (total(s) - u0)).abs() <= 1e-15 * u0);
        assert!((f(&s["relative_gap"]) - (total(s) - u0) / u0).abs() < 1e-12);
        assert_eq!(s["lowest"].as_bool().unwrap(), k == 0);
        if k > 0 {
            assert!(total(s) >= total(&states[k - 1]), "not sorted: {states:?}");
        }
        // Distinct: another state with the same facets lies further than the merge tolerance.
        for t in &states[..k] {
            let same_shape = t["facets"] == s["facets"] && t["regime"] == s["regime"];
            assert!(
                !same_shape || (total(s) - total(t)) > 1e-6 * u0,
                "{t} and {s} are one state"
            );
        }
    }
    // Every converged start is in exactly one state, with that state's facets and energy.
    let attempts = r["attempts"].as_array().unwrap();
    let converged: Vec<&Value> = attempts.iter().filter(|a| a["converged"] == true).collect();
    let listed: usize = states
        .iter()
        .map(|s| s["initials"].as_array().unwrap().len())
        .sum();
    assert_eq!(listed, converged.len());
    for a in converged {
        let holder: Vec<&Value> = states
            .iter()
            .filter(|s| s["initials"].as_array().unwrap().contains(&a["initial"]))
            .collect();
        assert_eq!(holder.len(), 1, "{a} in {holder:?}");
        assert_eq!(holder[0]["facets"], a["facets"]);
        let rel = (f(&a["energy_total"]) / total(holder[0]) - 1.0).abs();
        assert!(rel <= 1e-6, "{a} vs {}", holder[0]);
    }
    // The paper's rule (eq. theta): the rounded side count, where the model says faceted.
    let a = &r["analytic"];
    assert_eq!(a["regime"], "faceted");
    let rule = f(&a["sides"]).round();
    for s in states {
        let is_rule = s["facets"].as_f64() == Some(rule);
        assert_eq!(s["paper_rule"].as_bool().unwrap(), is_rule, "{s}");
    }
}

/// The human summary (and the plan report's table, built from the same rows) names the
/// lowest state and the paper's rule's, and lists each state on its own line.
#[test]
fn the_summary_lists_the_states_and_names_the_lowest_and_the_rule() {
    let dir = crate::common::tempdir("states-summary");
    let path = dir.join("spec.toml");
    let text = "name = \"arc\"\n[ribbon]\nmid_radius_mm = 100.0\nwidth_mm = 10.0\nopening_deg = 180.0\nthickness_mm = 0.5\nkappa_w = 1.5707963267948966\npoisson = 0.5\n[solver]\ntarget_triangles = 300\n";
    std::fs::write(&path, text).unwrap();
    let out = commands::predict::run_with(&path, None, false, &ctx()).unwrap();
    let json = commands::predict::run_with(&path, None, true, &ctx()).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    let r: Value = serde_json::from_str(&json.summary[0]).unwrap();
    let states = r["states"].as_array().unwrap();
    let rows: Vec<&String> = out
        .summary
        .iter()
        .filter(|l| l.starts_with("state "))
        .collect();
    assert_eq!(rows.len(), states.len());
    // Deep in the toroidal regime: one state, unfaceted, which is also the rule's.
    assert_eq!(states.len(), 1);
    assert!(
        rows[0].starts_with("state 1: toroidal: U = "),
        "{}",
        rows[0]
    );
    let u: f64 = rows[0]["state 1: toroidal: U = ".len()..]
        .split_whitespace()
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!((u / f(&states[0]["energy"]["total"]) - 1.0).abs() < 1e-4);
    let choice = out
        .summary
        .iter()
        .find(|l| l.starts_with("converged states: lowest / paper's rule: "))
        .expect("a line names the lowest state and the rule's");
    assert!(
        choice.contains("toroidal / unfaceted") && choice.contains("the lowest"),
        "{choice}"
    );
}

/// The first refusal's suggestion, `solver.target_triangles = N`, and `mesh_size_mm = h`.
fn suggestions(message: &str) -> (usize, f64) {
    let after = |key: &str| -> String {
        let rest = message.rsplit_once(key).expect(key).1;
        rest.split(|c: char| !(c.is_ascii_digit() || c == '.'))
            .next()
            .unwrap()
            .trim_end_matches('.')
            .to_string()
    };
    (
        after("solver.target_triangles = ").parse().unwrap(),
        after("solver.mesh_size_mm = ").parse().unwrap(),
    )
}

/// The stress corners that stop unconverged from flat on 200 triangles: thin (t/w = 1e-3),
/// strongly frustrated (kappa w >= pi), R/w = 1000 rings and 359-degree arcs, whose cells
/// are 250 times longer than wide. They are refused before the solve, naming the setting and
/// a value that passes; both suggested values pass.
#[test]
fn a_mesh_coarser_than_the_facets_is_refused_with_a_setting_that_works() {
    for kw in [PI, 4.0 * PI] {
        for span in ["closed = true", "opening_deg = 359.0"] {
            let text = format!(
                "name = \"c\"\n[ribbon]\nmid_radius_mm = 10000.0\nwidth_mm = 10.0\n{span}\nkappa_w = {kw:?}\nthickness_mm = 0.01\npoisson = 0.5\n[solver]\ntarget_triangles = 200\n"
            );
            let e = inputs(&Spec::parse(&text).unwrap(), &ProfileSet::bundled())
                .err()
                .unwrap_or_else(|| panic!("{span}, kappa w = {kw}: not refused"));
            let m = e.to_string();
            assert!(
                m.starts_with("`solver.target_triangles` = 200 is not allowed"),
                "{m}"
            );
            let (n, h) = suggestions(&m);
            assert!(n > 200);
            let by_n = text.replace("target_triangles = 200", &format!("target_triangles = {n}"));
            let (i, _) = inputs(&Spec::parse(&by_n).unwrap(), &ProfileSet::bundled())
                .unwrap_or_else(|e| panic!("the suggested {n} triangles: {e}"));
            // The suggestion is the fewest that pass, to a tenth.
            let fewer = text.replace(
                "target_triangles = 200",
                &format!("target_triangles = {}", n * 9 / 10),
            );
            assert!(inputs(&Spec::parse(&fewer).unwrap(), &ProfileSet::bundled()).is_err());
            // Measure the grid the solve builds: cells at most 100 times longer than wide.
            let m = ribbonfab::shell::build_model(&i.problem, &i.options).unwrap();
            let along = if span.starts_with("closed") {
                m.mesh.nt
            } else {
                m.mesh.nt - 1
            };
            let cell = 1e4 * i.problem.span.angle_rad() / along as f64;
            let across = 10.0 / (m.mesh.nu - 1) as f64;
            assert!(cell <= 100.0 * across, "{cell} x {across} mm cells");
            let by_h = text.replace("target_triangles = 200", &format!("mesh_size_mm = {h}"));
            inputs(&Spec::parse(&by_h).unwrap(), &ProfileSet::bundled())
                .unwrap_or_else(|e| panic!("the suggested mesh size {h}: {e}"));
            // A mesh size that is too coarse names that setting.
            let coarse = text.replace("target_triangles = 200", "mesh_size_mm = 5000.0");
            let e = inputs(&Spec::parse(&coarse).unwrap(), &ProfileSet::bundled()).unwrap_err();
            assert!(
                e.to_string().starts_with("`solver.mesh_size_mm` = 5000"),
                "{e}"
            );
        }
    }
}

/// A thin ring that can facet, meshed with cells of ordinary shape but longer than half a
/// facet R theta_c (eq. theta), is refused; a ribbon that cannot facet (toroidal beyond the
/// intermediate band) is not, with the same cells: a surface of revolution is smooth along
/// the ribbon.
#[test]
fn cells_longer_than_half_a_facet_are_refused_only_where_the_ribbon_can_facet() {
    let ring = |t: f64| {
        format!("name = \"c\"\n[ribbon]\nmid_radius_mm = 50.0\nwidth_mm = 10.0\nclosed = true\nkappa_w = {PI:?}\nthickness_mm = {t:?}\npoisson = 0.5\n[solver]\nmesh_size_mm = 40.0\n")
    };
    let e = inputs(&Spec::parse(&ring(0.05)).unwrap(), &ProfileSet::bundled()).unwrap_err();
    let m = e.to_string();
    assert!(
        m.starts_with("`solver.mesh_size_mm` = 40 is not allowed") && m.contains("eq. theta"),
        "{m}"
    );
    let (n, h) = suggestions(&m);
    for fix in [
        format!("target_triangles = {n}"),
        format!("mesh_size_mm = {h}"),
    ] {
        let t = ring(0.05).replace("mesh_size_mm = 40.0", &fix);
        inputs(&Spec::parse(&t).unwrap(), &ProfileSet::bundled())
            .unwrap_or_else(|e| panic!("{fix}: {e}"));
    }
    let (i, _) = inputs(&Spec::parse(&ring(5.0)).unwrap(), &ProfileSet::bundled()).unwrap();
    assert_eq!(
        i.analytic.regime,
        ribbonfab::theory::transitions::Regime::Toroidal
    );
}

/// On the default mesh a ribbon that can facet gets `ROWS_PER_RADIAN` rows across per radian
/// of kappa w, for its rolled cross-section, with fewer columns for the same budget. A spec
/// that names its mesh, or a ribbon beyond the intermediate band, keeps near-square cells;
/// where that many rows would leave columns longer than half a facet (eq. theta), fewer rows
/// are taken rather than the ribbon refused.
#[test]
fn the_default_mesh_of_a_ribbon_that_can_facet_has_rows_for_its_rolled_cross_section() {
    use ribbonfab::predict::resolve::ROWS_PER_RADIAN;
    let ring_at = |r: f64, t: f64, kw: f64, solver: &str| {
        format!("name = \"c\"\n[ribbon]\nmid_radius_mm = {r:?}\nwidth_mm = 10.0\nclosed = true\nkappa_w = {kw:?}\nthickness_mm = {t:?}\npoisson = 0.5\n{solver}")
    };
    let ring = |t: f64, kw: f64, solver: &str| ring_at(50.0, t, kw, solver);
    let grid = |text: &str| {
        let (i, _) = inputs(&Spec::parse(text).unwrap(), &ProfileSet::bundled())
            .unwrap_or_else(|e| panic!("{text}: {e}"));
        let m = ribbonfab::shell::build_model(&i.problem, &i.options).unwrap();
        (m.mesh.nu - 1, m.mesh.nt, m.mesh.faces.len(), i)
    };
    // The faceted scene's ring: near-square cells give it 8 rows, pi / 8 rad each.
    let (across, along, faces, i) = grid(&ring(0.05, PI, ""));
    assert_eq!(across, 12);
    assert!(PI / across as f64 <= 1.0 / ROWS_PER_RADIAN);
    assert!((faces as f64 / 3500.0 - 1.0).abs() < 0.02, "{faces} faces");
    assert_eq!(2 * across * along, faces);
    assert!(i.analytic.sides > 4.0);
    let (named, ..) = grid(&ring(0.05, PI, "[solver]\ntarget_triangles = 3500\n"));
    assert_eq!(named, 8);
    let (sized, ..) = grid(&ring(0.05, PI, "[solver]\nmesh_size_mm = 1.25\n"));
    assert_eq!(sized, 8);
    // Thick enough to stay toroidal beyond the band: a surface of revolution needs no rows.
    let (thick, _, _, i) = grid(&ring(2.0, PI, ""));
    assert_eq!(i.options.min_across, 0);
    assert_eq!(thick, 8);
    // Strongly curved thin rings: the full rule, or the most rows whose columns still draw
    // each facet with two cells and are not too long for their width.
    let mut backed_off = 0;
    for (r, kw) in [
        (50.0, 2.0 * PI),
        (50.0, 12.0),
        (200.0, 12.0),
        (400.0, 8.0),
        (400.0, 12.0),
    ] {
        let (across, along, _, i) = grid(&ring_at(r, 0.01, kw, ""));
        let rule = (ROWS_PER_RADIAN * kw).ceil() as usize;
        let facet_mm = r * i.analytic.theta_c_rad;
        let column_mm = |along: usize| std::f64::consts::TAU * r / along as f64;
        // The facet rule and the shell's cell aspect (at most 100 times longer than wide).
        let fits = |across: usize, along: usize| {
            column_mm(along) <= 0.5 * facet_mm && column_mm(along) <= 100.0 * 10.0 / across as f64
        };
        assert!(fits(across, along), "R = {r}, kappa w = {kw}");
        if i.options.min_across < rule {
            backed_off += 1;
            let (_, fewer) = ribbonfab::shell::mesh::resolution(
                10.0,
                std::f64::consts::TAU * r,
                3500,
                None,
                across + 2,
                true,
            );
            assert!(
                !fits(across + 2, fewer),
                "R = {r}, kappa w = {kw}: {across} rows"
            );
        } else {
            assert!(across >= rule, "R = {r}, kappa w = {kw}: {across} rows");
        }
    }
    assert!(backed_off > 0);
}

/// No bundled example spec, scene ribbon or sweep point is refused.
#[test]
fn no_bundled_example_is_refused_as_too_coarse() {
    let root = crate::common::root().join("examples");
    let profiles = ProfileSet::bundled();
    let mut checked = 0;
    for entry in std::fs::read_dir(&root).unwrap() {
        let p = entry.unwrap().path();
        if p.extension().is_some_and(|e| e == "toml") {
            let (spec, _) = Spec::load(&p).unwrap();
            inputs(&spec, &profiles).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            checked += 1;
        }
    }
    for entry in std::fs::read_dir(root.join("scenes")).unwrap() {
        let p = entry.unwrap().path();
        for spec in ribbonfab::scene::Scene::load(&p).unwrap().ribbons {
            inputs(&spec, &profiles).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            checked += 1;
        }
    }
    for entry in std::fs::read_dir(root.join("sweeps")).unwrap() {
        let p = entry.unwrap().path();
        let text = std::fs::read_to_string(&p).unwrap();
        let sweep = ribbonfab::sweep::Sweep::parse(&text, &p.display().to_string()).unwrap();
        for pt in &sweep.points {
            let spec = Spec {
                name: "point".into(),
                ribbon: ribbonfab::spec::Ribbon {
                    mid_radius_mm: pt.mid_radius_mm,
                    width_mm: pt.width_mm,
                    span: pt.span,
                    thickness_mm: Some(pt.thickness_mm),
                    kappa_per_mm: pt.kappa_per_mm,
                    poisson: Some(pt.poisson),
                    young_mpa: None,
                },
                print: None,
                cut: None,
                solver: sweep.solver.clone(),
                source: None,
            };
            inputs(&spec, &profiles)
                .unwrap_or_else(|e| panic!("{} point {}: {e}", p.display(), pt.index));
            checked += 1;
        }
    }
    assert!(checked > 100, "{checked} specs checked");
}

/// `solver.grading` takes "uniform" or "corners"; anything else is refused by name.
#[test]
fn an_unknown_grading_is_refused_by_name() {
    let text = thin_ring(5.0, 900) + "grading = \"adaptive\"\n";
    let e = ribbonfab::spec::Spec::parse(&text).unwrap_err().to_string();
    assert!(e.contains("solver.grading") && e.contains("corners"), "{e}");
    let ok = thin_ring(5.0, 900) + "grading = \"corners\"\n";
    assert!(ribbonfab::spec::Spec::parse(&ok).unwrap().solver.graded);
}

/// `solver.extra_seeds`: while the lowest state has as many sides as the most-sided polygon
/// seed tried, one more side is seeded, and while it has as few as the fewest-sided, one
/// fewer (down to 3 on a ring): one at a time, at most that many, so the answer is not the
/// edge of the range tried unless the bound is hit. The nucleation range's own solves are
/// the default prediction's, so the lowest state can only fall.
#[test]
fn a_lowest_state_at_the_edge_of_the_seeds_is_seeded_further_out() {
    let text = thin_ring(5.0, 900).replace("max_iterations", "extra_seeds = 3\nmax_iterations");
    let (i, _) = inputs(&Spec::parse(&text).unwrap(), &ProfileSet::bundled()).unwrap();
    let given: Vec<u64> = i
        .candidates
        .iter()
        .filter_map(|c| match c {
            ribbonfab::spec::Initial::Polygon { sides } => Some(*sides as u64),
            _ => None,
        })
        .collect();
    assert!(given.len() >= 2, "{:?}", i.candidates);
    let r = predict_json("states-extra", &text);
    let attempts = r["attempts"].as_array().unwrap();
    let seed = |a: &Value| {
        a["initial"]
            .as_str()
            .and_then(|s| s.strip_prefix("polygon="))
            .map(|n| n.parse::<u64>().unwrap())
    };
    // The lowest converged state among the first k attempts: (U, facets).
    let lowest = |k: usize| {
        attempts[..k]
            .iter()
            .filter(|a| a["converged"] == true)
            .map(|a| (f(&a["energy_total"]), a["facets"].as_u64()))
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .unwrap()
    };
    // The fewest- and most-sided polygon seeds among the first k attempts.
    let range = |k: usize| {
        let s: Vec<u64> = attempts[..k].iter().filter_map(seed).collect();
        (*s.iter().min().unwrap(), *s.iter().max().unwrap())
    };
    let n_given = i.candidates.len();
    let extras = &attempts[n_given..];
    for (k, a) in extras.iter().enumerate() {
        // Each extra seed follows a lowest state at an edge, one side past it.
        let (_, m) = lowest(n_given + k);
        let m = m.expect("a faceted lowest state");
        let (lo, hi) = range(n_given + k);
        let next = if m >= hi {
            m + 1
        } else if m <= lo && m > 3 {
            m - 1
        } else {
            panic!("seeded {a} with the lowest at {m} sides inside {lo}..{hi}")
        };
        assert_eq!(seed(a), Some(next), "{a}");
    }
    assert!(extras.len() <= 3);
    let (u_end, m_end) = lowest(attempts.len());
    if extras.len() < 3 {
        // Stopped before the bound: the lowest is inside the range tried (or at 3 sides).
        let (lo, hi) = range(attempts.len());
        let m = m_end.unwrap_or(0);
        assert!(
            (lo < m && m < hi) || (m <= lo && m <= 3),
            "stopped at the edge: {attempts:?}"
        );
    }
    // The top-level answer is the lowest over every seed, never above the range's own.
    assert_eq!(f(&r["energy"]["total"]), u_end);
    assert!(u_end <= lowest(n_given).0);
    assert_eq!(r["facets"].as_u64(), m_end);
    // This ring's lowest sits at an edge of the range on this mesh, so the search runs.
    assert!(!extras.is_empty(), "{attempts:?}");
    // The key is validated by name.
    let bad = thin_ring(5.0, 900).replace("max_iterations", "extra_seeds = 9\nmax_iterations");
    let e = Spec::parse(&bad).unwrap_err().to_string();
    assert!(
        e.contains("solver.extra_seeds") && e.contains("[0, 8]"),
        "{e}"
    );
}

/// `solver.rank_refinement`: the close faceted states are re-solved on a finer mesh graded at
/// their own corners, and the list is ranked by it; the target mesh's U stays beside it.
#[test]
fn close_states_are_ranked_on_the_finer_mesh() {
    let text = thin_ring(5.0, 900).replace(
        "max_iterations",
        "rank_refinement = [2.0]\nrank_within = 1.0\nmax_iterations",
    );
    let r = predict_json("states-rank", &text);
    let states = r["states"].as_array().unwrap();
    let refined: Vec<&Value> = states
        .iter()
        .filter(|s| s["refined"][0].is_object())
        .collect();
    assert!(refined.len() >= 2, "{states:?}");
    let fine = |s: &Value| f(&s["refined"][0]["energy"]["total"]);
    for (k, s) in refined.iter().enumerate() {
        let l = &s["refined"][0];
        // About twice the target mesh's triangles, and a state of the same ring: the finer
        // mesh resolves the corners, so U moves by the coarse mesh's error (a quarter on
        // 900 equal columns), not by a factor.
        let tri = f(&l["triangles"]) / f(&s["triangles"]);
        assert!((1.8..=2.2).contains(&tri), "{l}");
        let du = fine(s) / f(&s["energy"]["total"]) - 1.0;
        assert!(du.abs() < 0.5, "{s}");
        if k > 0 && refined.iter().all(|s| s["refined"][0]["converged"] == true) {
            assert!(
                fine(s) >= fine(refined[k - 1]),
                "not ranked by the fine U: {refined:?}"
            );
        }
    }
    // The contenders lead the list, and the lowest is the first.
    assert!(states[0]["refined"][0].is_object());
    assert_eq!(states[0]["lowest"], true);
    assert_eq!(r["facets"], states[0]["facets"]);
    assert_eq!(f(&r["energy"]["total"]), f(&states[0]["energy"]["total"]));
    // The key is validated by name.
    let bad = thin_ring(5.0, 900).replace(
        "max_iterations",
        "rank_refinement = [2.0, 1.5]\nmax_iterations",
    );
    let e = Spec::parse(&bad).unwrap_err().to_string();
    assert!(
        e.contains("solver.rank_refinement") && e.contains("increasing"),
        "{e}"
    );
}
