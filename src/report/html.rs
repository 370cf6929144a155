//! One self-contained `report.html`: numbers in tables, pictures inlined as SVG. No script,
//! no stylesheet link, no font download: it reads offline.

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

/// The whole page.
pub fn page(title: &str, sections: &[Section]) -> String {
    let mut h = String::new();
    h.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    h.push_str(&format!("<title>{}</title>\n", escape(title)));
    h.push_str(
        "<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}\
         table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;padding:3px 8px;text-align:left}\
         td.v{font-family:monospace}figure{margin:1em 0}svg{max-width:100%;height:auto}</style>\n",
    );
    h.push_str("</head>\n<body>\n");
    h.push_str(&format!("<h1>{}</h1>\n", escape(title)));
    for s in sections {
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
        for f in &s.figures {
            h.push_str("<figure>\n");
            h.push_str(inline_svg(f));
            h.push_str("\n</figure>\n");
        }
    }
    h.push_str("</body>\n</html>\n");
    h
}
