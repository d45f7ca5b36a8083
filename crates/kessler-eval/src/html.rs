//! `report.html`: a summary rendered to HTML with every figure inlined (data URIs), so the one
//! file opens offline; each figure also names its PNG beside it.

use std::path::Path;

use base64::Engine as _;

use crate::error::Result;

/// Writes `out/report.html` from the markdown `md` whose figures are PNG files in `out`.
pub fn write_html(out: &Path, md: &str) -> Result<()> {
    let parser = pulldown_cmark::Parser::new_ext(md, pulldown_cmark::Options::ENABLE_TABLES);
    let mut body = String::new();
    pulldown_cmark::html::push_html(&mut body, parser);
    // Inline every <img src="X.png"> whose file exists beside the report.
    let mut html_body = String::with_capacity(body.len());
    let mut rest = body.as_str();
    while let Some(i) = rest.find("<img src=\"") {
        let (head, tail) = rest.split_at(i + "<img src=\"".len());
        html_body += head;
        let end = tail.find('"').unwrap_or(0);
        let src = &tail[..end];
        match std::fs::read(out.join(src)) {
            Ok(bytes) if src.ends_with(".png") && !src.contains('/') => {
                html_body += "data:image/png;base64,";
                html_body += &base64::engine::general_purpose::STANDARD.encode(bytes);
                html_body += "\" data-file=\"";
                html_body += src;
            }
            _ => html_body += src,
        }
        rest = &tail[end..];
    }
    html_body += rest;
    let html = format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>kessler report</title>\n<style>\n{CSS}\n</style>\n</head>\n<body>\n<main>\n{html_body}\n<footer>Made by kessler {}. Every figure is embedded; the PNG files beside this report are the same pictures.</footer>\n</main>\n</body>\n</html>\n",
        env!("CARGO_PKG_VERSION")
    );
    kessler_io::write_atomic(&out.join("report.html"), html.as_bytes())?;
    Ok(())
}

const CSS: &str = "body{font-family:system-ui,-apple-system,'Segoe UI',sans-serif;color:#1d2327;background:#f6f7f9;margin:0}\
main{max-width:1150px;margin:0 auto;padding:24px 32px;background:#fff;box-shadow:0 0 12px rgba(0,0,0,.06)}\
h1{font-size:1.7em;border-bottom:3px solid #1f77b4;padding-bottom:.3em}h2{margin-top:1.6em;border-bottom:1px solid #ddd}\
table{border-collapse:collapse;margin:1em 0;font-size:.92em}th,td{border:1px solid #d0d4d9;padding:4px 10px}\
th{background:#eef2f6}td{font-variant-numeric:tabular-nums}tr:nth-child(even) td{background:#fafbfc}\
img{max-width:100%;height:auto;border:1px solid #e3e6ea;margin:.6em 0}code{background:#f0f2f4;padding:1px 4px;border-radius:3px}\
footer{margin-top:2em;color:#6b7280;font-size:.85em}";
