//! Property tests: any valid ribbon spec parses to the values written; any truncated or
//! mutated spec text gives a clean error (never a panic).

use proptest::prelude::*;
use ribbonfab::spec::{Span, Spec};

fn spec_text(r: f64, w_frac: f64, open: Option<f64>, kw: f64, t: f64, nu: f64) -> String {
    let w = r * w_frac;
    let span = match open {
        Some(d) => format!("opening_deg = {d:?}"),
        None => "closed = true".into(),
    };
    format!(
        "[ribbon]\nmid_radius_mm = {r:?}\nwidth_mm = {w:?}\n{span}\nthickness_mm = {t:?}\nkappa_w = {kw:?}\npoisson = {nu:?}\n"
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn valid_specs_round_trip(
        r in 1.0f64..500.0,
        w_frac in 0.01f64..1.9,
        open in proptest::option::of(1.0f64..359.0),
        kw in 0.001f64..12.5,
        t_frac in 0.001f64..0.5,
        nu in 0.0f64..0.5,
    ) {
        let w = r * w_frac;
        let t = w * t_frac;
        let s = Spec::parse(&spec_text(r, w_frac, open, kw, t, nu)).unwrap();
        prop_assert_eq!(s.ribbon.mid_radius_mm, r);
        prop_assert_eq!(s.ribbon.width_mm, w);
        prop_assert!((s.ribbon.kappa_w() - kw).abs() <= 1e-12 * kw);
        match (open, s.ribbon.span) {
            (Some(d), Span::Arc { opening_rad }) => prop_assert!((opening_rad - d.to_radians()).abs() < 1e-12),
            (None, Span::Closed) => {}
            other => prop_assert!(false, "span mismatch {:?}", other),
        }
    }

    #[test]
    fn truncated_specs_never_panic(cut in 0usize..400) {
        let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/half-ring.toml")).unwrap();
        let cut = cut.min(text.len());
        let prefix = &text[..text.floor_char_boundary(cut)];
        let _ = Spec::parse(prefix);
    }

    #[test]
    fn mutated_specs_never_panic(pos in 0usize..400, byte in any::<u8>()) {
        let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/half-ring.toml")).unwrap();
        let mut bytes = text.into_bytes();
        let p = pos % bytes.len();
        bytes[p] = byte;
        if let Ok(s) = String::from_utf8(bytes) {
            match Spec::parse(&s) {
                Ok(spec) => prop_assert!(spec.ribbon.width_mm < 2.0 * spec.ribbon.mid_radius_mm),
                Err(e) => prop_assert!(!e.to_string().is_empty()),
            }
        }
    }
}
