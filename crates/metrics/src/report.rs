//! A one-page HTML report of a results folder: its summary tables (every
//! `*summary.csv`, as written by `daylight metrics` and `daylight glare`)
//! and its pictures (every `.png`, linked and shown), in name order.
//!
//! Plain HTML with inline CSS and relative links, so the folder can be
//! moved, mailed or served as it is; nothing is fetched from elsewhere.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::error::{MetricsError, Result};

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn files_with(dir: &Path, pred: impl Fn(&str) -> bool) -> Result<Vec<PathBuf>> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| MetricsError::from(e).in_file(dir))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.file_name().and_then(|n| n.to_str()).is_some_and(&pred))
        .collect();
    v.sort();
    Ok(v)
}

/// Writes `dir/report.html` and returns its path.
pub fn write_report(dir: impl AsRef<Path>, title: &str) -> Result<PathBuf> {
    let dir = dir.as_ref();
    let tables = files_with(dir, |n| n.ends_with("summary.csv"))?;
    let pictures = files_with(dir, |n| n.ends_with(".png"))?;
    if tables.is_empty() && pictures.is_empty() {
        return Err(MetricsError::parse(
            "nothing to report: no *summary.csv and no .png in the folder",
        )
        .in_file(dir));
    }
    let mut h = String::new();
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{t}</title>\n\
         <style>body{{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}}\
         table{{border-collapse:collapse;margin:1em 0}}td,th{{border:1px solid #bbb;padding:3px 8px;text-align:right}}\
         figure{{display:inline-block;margin:1em}}img{{max-width:100%;border:1px solid #ddd}}</style></head>\n\
         <body><h1>{t}</h1>\n",
        t = escape(title)
    );
    for t in &tables {
        let text = std::fs::read_to_string(t).map_err(|e| MetricsError::from(e).in_file(t))?;
        let name = t.file_name().and_then(|n| n.to_str()).unwrap_or("");
        let _ = write!(h, "<h2>{}</h2>\n<table>\n", escape(name));
        for (i, line) in text.lines().enumerate() {
            let cell = if i == 0 { "th" } else { "td" };
            h.push_str("<tr>");
            for f in line.split(',') {
                let _ = write!(h, "<{cell}>{}</{cell}>", escape(f));
            }
            h.push_str("</tr>\n");
        }
        h.push_str("</table>\n");
    }
    if !pictures.is_empty() {
        h.push_str("<h2>Pictures</h2>\n");
    }
    for p in &pictures {
        let name = escape(p.file_name().and_then(|n| n.to_str()).unwrap_or(""));
        let _ = writeln!(
            h,
            "<figure><a href=\"{name}\"><img src=\"{name}\" alt=\"{name}\"></a><figcaption>{name}</figcaption></figure>"
        );
    }
    h.push_str("</body></html>\n");
    let out = dir.join("report.html");
    std::fs::write(&out, h).map_err(|e| MetricsError::from(e).in_file(&out))?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn report_lists_tables_and_pictures() {
        let d = tempfile::tempdir().unwrap();
        assert!(write_report(d.path(), "x").is_err());
        std::fs::write(d.path().join("grid_summary.csv"), "grid,sDA\ndesk,<50>\n").unwrap();
        std::fs::write(d.path().join("b.png"), b"").unwrap();
        std::fs::write(d.path().join("a.png"), b"").unwrap();
        let out = write_report(d.path(), "Office & co").unwrap();
        let html = std::fs::read_to_string(out).unwrap();
        assert!(html.contains("<title>Office &amp; co</title>"));
        assert!(html.contains("<th>sDA</th>") && html.contains("<td>&lt;50&gt;</td>"));
        let (a, b) = (
            html.find("src=\"a.png\"").unwrap(),
            html.find("src=\"b.png\"").unwrap(),
        );
        assert!(a < b);
    }
}
