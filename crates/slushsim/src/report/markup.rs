//! The HTML pieces every report page is made of (the run, rolling and study
//! reports): one page head and style, key–value rows, table headers, the
//! figures embedded as base64 PNG, the closing scenario listing. Text is
//! escaped here, once.

use base64::Engine as _;

use crate::figures::Figure;

/// `s` with the characters HTML gives a meaning escaped.
pub(crate) fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The style of every report page.
const STYLE: &str = "body{font-family:'DejaVu Sans',Helvetica,Arial,sans-serif;max-width:1250px;margin:2em auto;padding:0 1em;color:#222}\n\
     table{border-collapse:collapse;margin:0.5em 0 1.5em}th,td{border:1px solid #bbb;padding:0.3em 0.7em;text-align:left;vertical-align:top}\n\
     th{background:#f2f2f2}td.num{text-align:right;font-family:monospace}.pass{color:#176b1d;font-weight:bold}.fail{color:#b00;font-weight:bold}.na{color:#777}\n\
     figure{margin:1.5em 0}img{max-width:100%;border:1px solid #ddd}figcaption{color:#555}pre{background:#f7f7f7;padding:1em;overflow:auto;font-size:90%}\n";

/// The start of a page titled `title`, up to its `<h1>`.
pub fn head(title: &str) -> String {
    let t = esc(title);
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>{t}</title>\n<style>\n{STYLE}</style></head><body>\n<h1>{t}</h1>\n"
    )
}

/// A table row: the key as a header cell, the value as a cell.
pub fn row(k: &str, v: String) -> String {
    format!("<tr><th>{}</th><td>{}</td></tr>\n", esc(k), esc(&v))
}

/// The opening of a table with the column headers `columns`.
pub(crate) fn table_head(columns: &[&str]) -> String {
    let mut h = String::from("<table><tr>");
    for c in columns {
        h.push_str(&format!("<th>{}</th>", esc(c)));
    }
    h.push_str("</tr>\n");
    h
}

/// The figures, each embedded as a base64 PNG with its title as caption.
pub fn figures(figures: &[Figure]) -> String {
    let b64 = base64::engine::general_purpose::STANDARD;
    let mut h = String::new();
    for f in figures {
        h.push_str(&format!(
            "<figure id=\"{}\"><img alt=\"{}\" width=\"{}\" height=\"{}\" src=\"data:image/png;base64,{}\"><figcaption>{}</figcaption></figure>\n",
            esc(&f.name),
            esc(&f.title),
            f.width,
            f.height,
            b64.encode(&f.png),
            esc(&f.title)
        ));
    }
    h
}

/// The last section, `heading` over the scenario as TOML text, and the end of the page.
pub(crate) fn scenario_and_end<T: serde::Serialize>(heading: &str, scenario: &T) -> String {
    format!(
        "<h2>{}</h2>\n<pre>{}</pre>\n</body></html>\n",
        esc(heading),
        esc(&toml::to_string(scenario).unwrap_or_default())
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_is_escaped_and_the_head_is_one_page_start() {
        assert_eq!(esc("a<b & \"c\">"), "a&lt;b &amp; &quot;c&quot;&gt;");
        assert_eq!(
            row("μ̄ <peak>", "1 & 2".into()),
            "<tr><th>μ̄ &lt;peak&gt;</th><td>1 &amp; 2</td></tr>\n"
        );
        assert_eq!(
            table_head(&["key", "S<sub>1</sub>"]),
            "<table><tr><th>key</th><th>S&lt;sub&gt;1&lt;/sub&gt;</th></tr>\n"
        );
        let h = head("slushsim study report");
        assert!(h.starts_with("<!DOCTYPE html>"));
        assert!(h.ends_with("<h1>slushsim study report</h1>\n"));
        assert_eq!(h.matches("<style>").count(), 1);
    }
}
