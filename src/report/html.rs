//! The page: escaping, tables, and the document shell with its inline style sheet and its
//! one small script (it opens the folded section a link points at).

use std::fmt::Write;

/// Text escaped for HTML element content and attribute values.
pub fn esc(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&#39;"),
            c => o.push(c),
        }
    }
    o
}

/// A cell of a table: text (escaped here), a number (right-aligned) or markup.
pub enum Td {
    Text(String),
    Num(f64),
    Html(String),
}

/// A table with a header row; `class` styles it.
pub fn table(class: &str, header: &[String], rows: &[Vec<Td>]) -> String {
    let mut s = String::new();
    let _ = write!(s, r#"<div class="scroll"><table class="{class}"><thead><tr>"#);
    for h in header {
        let _ = write!(s, "<th>{}</th>", esc(h));
    }
    s.push_str("</tr></thead><tbody>");
    for r in rows {
        s.push_str("<tr>");
        for c in r {
            match c {
                Td::Text(t) => {
                    let _ = write!(s, "<td>{}</td>", esc(t));
                }
                Td::Num(v) => {
                    let _ = write!(s, r#"<td class="n">{}</td>"#, super::svg::num(*v));
                }
                Td::Html(h) => {
                    let _ = write!(s, "<td>{h}</td>");
                }
            }
        }
        s.push_str("</tr>");
    }
    s.push_str("</tbody></table></div>");
    s
}

/// One entry of the page's contents and its section.
pub struct Section {
    pub id: String,
    pub title: String,
    pub body: String,
}

const STYLE: &str = "body{font:14px/1.45 system-ui,-apple-system,'Segoe UI',sans-serif;margin:0;color:#1d2430;background:#f6f7f9}\
header{background:#1f3b5a;color:#fff;padding:18px 28px}header h1{margin:0 0 4px;font-size:22px}header p{margin:0;opacity:.85}\
nav{padding:8px 28px;background:#e8ecf1;position:sticky;top:0;z-index:1}nav a{margin-right:14px;color:#1f3b5a}\
main{padding:8px 28px 40px}section{background:#fff;border:1px solid #dde2e8;border-radius:6px;padding:4px 18px 14px;margin:14px 0}\
h2{font-size:18px;border-bottom:1px solid #e3e7ec;padding-bottom:4px}h3{font-size:15px;margin:14px 0 6px}\
table{border-collapse:collapse;font-size:12.5px}th,td{border:1px solid #dde2e8;padding:2px 7px;text-align:left;white-space:nowrap}\
th{background:#f0f3f6;position:sticky;top:0}td.n{text-align:right;font-variant-numeric:tabular-nums}\
.scroll{max-height:480px;overflow:auto;margin:6px 0}tr:target,details:target>summary{background:#fff4c2}\
.charts{display:flex;flex-wrap:wrap;gap:6px}details{margin:6px 0}summary{cursor:pointer;font-weight:600}\
pre{background:#f4f5f7;padding:8px;overflow:auto;max-height:360px;font-size:12px}.ok{color:#16794a}.bad{color:#b3261e}\
.chart{background:#fff}.chart text{font:11px system-ui,sans-serif;fill:#333}.chart .head{font-weight:600;font-size:12px}\
.chart .note{fill:#777}.chart .label{fill:#555}.grid{stroke:#eceff3;fill:none}.frame{fill:none;stroke:#9aa3ad}\
.bar{fill:#4f7cac}.mark{stroke:#c0392b;stroke-width:2;stroke-dasharray:4 2}\
.dots{stroke:#4f7cac;stroke-width:4;stroke-linecap:round;opacity:.55;fill:none}.critical{fill:#c0392b;stroke:#fff}\
.s0{fill:#4f7cac}.s1{fill:#e39b3b}.whisker{stroke:#222;fill:none}\
.l0,.l1,.l2,.l3{fill:none;stroke-width:1.6}.l0{stroke:#1f77b4}.l1{stroke:#d62728}.l2{stroke:#2ca02c}.l3{stroke:#9467bd}\
.muted{color:#667}";

/// Opens the `<details>` a link's target is in (or is), so `#case-17` shows case 17.
const SCRIPT: &str = "(function(){function show(){var id=decodeURIComponent(location.hash.slice(1));if(!id)return;\
var e=document.getElementById(id);for(var p=e;p;p=p.parentElement){if(p.tagName==='DETAILS')p.open=true;}\
if(e)e.scrollIntoView();}window.addEventListener('hashchange',show);show();\
document.body.setAttribute('data-report-ready','1');})();";

/// The whole document.
pub fn page(title: &str, subtitle: &str, sections: &[Section], footer: &str) -> String {
    let mut s = String::with_capacity(sections.iter().map(|x| x.body.len()).sum::<usize>() + 8192);
    let _ = write!(
        s,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>{}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n<header><h1>{}</h1><p>{}</p></header>\n<nav>",
        esc(title),
        esc(title),
        esc(subtitle)
    );
    for x in sections {
        let _ = write!(s, "<a href=\"#{}\">{}</a>", esc(&x.id), esc(&x.title));
    }
    s.push_str("</nav>\n<main>\n");
    for x in sections {
        let _ = write!(s, "<section id=\"{}\">\n<h2>{}</h2>\n{}\n</section>\n", esc(&x.id), esc(&x.title), x.body);
    }
    let _ = write!(
        s,
        "</main>\n<footer class=\"muted\" style=\"padding:0 28px 20px\">{}</footer>\n<script>{SCRIPT}</script>\n</body>\n</html>\n",
        esc(footer)
    );
    s
}

#[cfg(test)]
mod tests {
    #[test]
    fn escapes_markup() {
        assert_eq!(super::esc(r#"<a href="x">&'"#), "&lt;a href=&quot;x&quot;&gt;&amp;&#39;");
    }
}
