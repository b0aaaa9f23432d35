//! `stride index` and the pages of result folders: HTML showing the figures, each with its
//! caption ("Fig. N — what it shows"), and for a sweep a table of its points.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use stride_dynamics::Num;
use stride_sweep::{PointStatus, SweepPoint, SweepResult};

use crate::figures::{caption, Figure};
use crate::output::write_atomic;

/// `text` with the characters HTML gives a meaning (`&`, `<`, `>`, `"`) escaped.
pub(super) fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The start of a page titled `title`, up to and including its heading.
pub(super) fn head(title: &str) -> String {
    let title = escape(title);
    format!(
        "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>{title}</title>\
         <style>body{{font-family:sans-serif;max-width:1100px;margin:auto}}\
         img{{max-width:100%}}figure{{margin:2em 0}}figcaption{{margin-top:0.5em}}\
         table{{border-collapse:collapse}}td,th{{border:1px solid #ccc;padding:2px 6px;\
         text-align:right}}td:last-child{{text-align:left}}</style>\
         </head><body><h1>{title}</h1>\n"
    )
}

/// The `<figure>` of `f`, its image given relative to the folder `base` of the page.
pub(super) fn figure_html(base: &Path, f: &Figure) -> String {
    let svg = f.stem.with_extension("svg");
    let rel = svg.strip_prefix(base).unwrap_or(&svg);
    let caption = escape(&f.caption);
    format!(
        "<figure><img src=\"{}\" alt=\"{caption}\"><figcaption>{caption}</figcaption></figure>\n",
        escape(&rel.display().to_string()),
    )
}

/// The heading of the section of result folder `dir` on a page in `base`: its name, with
/// a link to its own page if it has one (nothing for an empty path).
fn heading(dir: &Path, base: &Path) -> Result<String> {
    if dir.as_os_str().is_empty() {
        return Ok(String::new());
    }
    let name = escape(&dir.display().to_string());
    let page = dir.join("index.html");
    Ok(if page.is_file() {
        let href = escape(&relative_to(&page, base)?.display().to_string());
        format!("<h2>{name} (<a href=\"{href}\">its page</a>)</h2>\n")
    } else {
        format!("<h2>{name}</h2>\n")
    })
}

/// A page of figures in sections: each a result folder (a heading, linking to the folder's
/// own page if it has one; none for an empty path) and its figures.
pub(crate) fn write_index(
    path: &Path,
    title: &str,
    sections: &[(PathBuf, Vec<Figure>)],
) -> Result<()> {
    let base = path.parent().unwrap_or(Path::new("."));
    let mut html = head(title);
    for (dir, figs) in sections {
        html.push_str(&heading(dir, base)?);
        for f in figs {
            html.push_str(&figure_html(base, f));
        }
    }
    html.push_str("</body></html>\n");
    write_atomic(path, html.as_bytes())
}

/// A point's status for people: `ok`, or the status and its reason.
pub(crate) fn status_text(status: PointStatus, reason: Option<&str>) -> String {
    match status {
        PointStatus::Ok => "ok".to_string(),
        other => format!("{other}: {}", reason.unwrap_or_default()),
    }
}

/// One row of the table of a sweep's points.
fn point_row(p: &SweepPoint) -> String {
    let opt =
        |v: Option<f64>, digits: usize| v.map_or("-".to_string(), |x| format!("{x:.digits$}"));
    let status = status_text(p.status, p.reason.as_deref());
    format!(
        "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
        Num(p.step_length_m),
        Num(p.s_c),
        Num(p.mu),
        opt(p.step_time_s, 4),
        opt(p.speed_kmh, 3),
        escape(&status)
    )
}

/// What a sweep found, one paragraph per `(s_c, mu)` refined, or that no point is
/// certified.
fn findings(result: &SweepResult) -> String {
    let certified = result
        .points
        .iter()
        .filter(|p| p.status == PointStatus::Ok)
        .count();
    let mut html = format!(
        "<p>{} points, {certified} with a certified step. Files: <a href=\"sweep.csv\">sweep.csv</a>, \
         <a href=\"sweep.json\">sweep.json</a>, <a href=\"points.jsonl\">points.jsonl</a>.</p>\n",
        result.points.len()
    );
    if result.best.is_none() {
        html.push_str("<p>No certified point: no fastest or longest step.</p>\n");
    }
    for b in &result.refined {
        let f = &b.fastest;
        html.push_str(&format!(
            "<p>s_c = {}, mu = {}: fastest step (refined to 1 mm) D_s = {:.4} m, {:.3} km/h, T = {:.4} s",
            Num(f.s_c),
            Num(f.mu),
            f.step_length_m,
            f.speed_kmh.unwrap_or(f64::NAN),
            f.step_time_s.unwrap_or(f64::NAN)
        ));
        if let Some(l) = b.longest_feasible_m {
            html.push_str(&format!("; longest feasible step (to 1 mm) {l:.4} m"));
        }
        html.push_str(".</p>\n");
    }
    html
}

/// The page of a sweep folder: what it found, Fig. 19 and a table of every point.
pub(crate) fn write_sweep_index(path: &Path, result: &SweepResult, fig: &Figure) -> Result<()> {
    let base = path.parent().unwrap_or(Path::new("."));
    let mut html = head("stride sweep");
    html.push_str(&findings(result));
    html.push_str(&figure_html(base, fig));
    html.push_str(
        "<table><caption>The points of the sweep, in grid order</caption>\n<tr><th>D_s (m)</th>\
         <th>s_c</th><th>mu</th><th>T (s)</th><th>V (km/h)</th><th>status</th></tr>\n",
    );
    for p in &result.points {
        html.push_str(&point_row(p));
    }
    html.push_str("</table>\n</body></html>\n");
    write_atomic(path, html.as_bytes())
}

/// `path` relative to the folder `base` when it is inside it (both taken from the current
/// folder when relative), else absolute.
fn relative_to(path: &Path, base: &Path) -> Result<PathBuf> {
    let cwd = std::env::current_dir()?;
    let abs = |p: &Path| {
        if p.is_absolute() {
            p.to_path_buf()
        } else {
            cwd.join(p)
        }
    };
    let (path, base) = (abs(path), abs(base));
    Ok(path
        .strip_prefix(&base)
        .map(Path::to_path_buf)
        .unwrap_or(path))
}

/// `stride index`: one page showing the figures of result folders, a section per folder,
/// each figure with its caption (the tool's, or its file name for another SVG).
pub fn index(dirs: &[PathBuf], out: &Path) -> Result<()> {
    let base = out.parent().unwrap_or(Path::new("."));
    let mut sections = Vec::new();
    for dir in dirs {
        let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
            .with_context(|| format!("cannot list {}", dir.display()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "svg"))
            .collect();
        entries.sort();
        let mut figs = Vec::new();
        for svg in entries {
            let name = svg
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            let rel = relative_to(&svg.with_extension(""), base)?;
            figs.push(Figure {
                stem: base.join(rel),
                caption: caption(&name).map_or_else(|| format!("{name}.svg"), str::to_string),
            });
        }
        sections.push((dir.to_path_buf(), figs));
    }
    write_index(out, "stride: figures", &sections)
}
