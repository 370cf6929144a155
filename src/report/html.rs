//! One self-contained `report.html`: numbers in tables, pictures inlined as SVG, and, where
//! a section has one, the interactive 3-D view ([`super::view3d`]) with its script inline. No
//! link, no font, no download: it reads offline.

/// A report section: a heading, rows of (name, value) and inline SVG figures.
#[derive(Debug, Clone, Default)]
pub struct Section {
    /// The section's title.
    pub heading: String,
    /// (quantity, value) rows of its table.
    pub rows: Vec<(String, String)>,
    /// SVG documents, inlined in order.
    pub figures: Vec<String>,
    /// Paragraphs under the figures.
    pub notes: Vec<String>,
}

/// Escape text for HTML.
pub(crate) fn escape(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            _ => o.push(c),
        }
    }
    o
}

/// Strip an XML declaration so the SVG can be inlined in HTML.
fn inline_svg(svg: &str) -> &str {
    match svg.find("<svg") {
        Some(i) => &svg[i..],
        None => svg,
    }
}

/// The `id="..."` values an SVG defines, in order of first appearance.
fn ids(svg: &str) -> Vec<&str> {
    let mut out: Vec<&str> = Vec::new();
    let mut rest = svg;
    while let Some(i) = rest.find(" id=\"") {
        rest = &rest[i + 5..];
        let end = rest.find('"').unwrap_or(rest.len());
        if !out.contains(&&rest[..end]) {
            out.push(&rest[..end]);
        }
        rest = &rest[end..];
    }
    out
}

/// Every id of an inlined SVG and every reference to it prefixed with `prefix`: one HTML
/// document is one id space, so two charts that each define `plotarea` would otherwise clip
/// each other's drawing.
pub(crate) fn prefix_ids(svg: &str, prefix: &str) -> String {
    let mut s = svg.to_string();
    for id in ids(svg) {
        for (from, to) in [
            (format!(" id=\"{id}\""), format!(" id=\"{prefix}{id}\"")),
            (format!("url(#{id})"), format!("url(#{prefix}{id})")),
            (format!("href=\"#{id}\""), format!("href=\"#{prefix}{id}\"")),
        ] {
            s = s.replace(&from, &to);
        }
    }
    s
}

/// The whole page.
pub fn page(title: &str, sections: &[Section]) -> String {
    page_with_views(title, sections, &[])
}

/// The whole page; `views[i]`, when given, is section i's interactive 3-D view (HTML from
/// [`super::view3d::html`]), placed above its figures.
pub fn page_with_views(title: &str, sections: &[Section], views: &[Option<String>]) -> String {
    let mut h = String::new();
    h.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    h.push_str(&format!("<title>{}</title>\n", escape(title)));
    h.push_str(
        "<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}\
         table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;padding:3px 8px;text-align:left}\
         td.v{font-family:monospace}figure{margin:1em 0}svg{max-width:100%;height:auto}\
         .view3d canvas{border:1px solid #bbb;max-width:100%;cursor:grab}.view3d .ctl{margin:4px 0}\
         .view3d .hint{color:#666}.view3d .bar{width:360px;height:12px}\
         .view3d .barlabel{width:360px;display:flex;justify-content:space-between;font-size:13px}</style>\n",
    );
    h.push_str("</head>\n<body>\n");
    h.push_str(&format!("<h1>{}</h1>\n", escape(title)));
    let mut figure = 0;
    for (i, s) in sections.iter().enumerate() {
        h.push_str(&format!("<h2>{}</h2>\n", escape(&s.heading)));
        if !s.rows.is_empty() {
            h.push_str("<table>\n");
            for (k, v) in &s.rows {
                h.push_str(&format!(
                    "<tr><th>{}</th><td class=\"v\">{}</td></tr>\n",
                    escape(k),
                    escape(v)
                ));
            }
            h.push_str("</table>\n");
        }
        for n in &s.notes {
            h.push_str(&format!("<p>{}</p>\n", escape(n)));
        }
        if let Some(Some(v)) = views.get(i) {
            h.push_str(v);
        }
        for f in &s.figures {
            figure += 1;
            h.push_str("<figure>\n");
            h.push_str(&prefix_ids(inline_svg(f), &format!("f{figure}-")));
            h.push_str("\n</figure>\n");
        }
    }
    if views.iter().any(Option::is_some) {
        h.push_str("<script>\n");
        h.push_str(super::view3d::SCRIPT);
        h.push_str("</script>\n");
    }
    h.push_str("</body>\n</html>\n");
    h
}
