//! `stride index`: an HTML page of result figures.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

use crate::figures::Figure;
use crate::output::write_atomic;

pub(crate) fn write_index(path: &Path, title: &str, figs: &[Figure]) -> Result<()> {
    let base = path.parent().unwrap_or(Path::new("."));
    let mut html = format!(
        "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>{title}</title>\
         <style>body{{font-family:sans-serif;max-width:1000px;margin:auto}}img{{max-width:100%}}</style>\
         </head><body><h1>{title}</h1>\n"
    );
    for f in figs {
        let svg = f.stem.with_extension("svg");
        let rel = svg.strip_prefix(base).unwrap_or(&svg);
        html.push_str(&format!(
            "<figure><img src=\"{}\" alt=\"{}\"><figcaption>{}</figcaption></figure>\n",
            rel.display(),
            f.caption,
            f.caption
        ));
    }
    html.push_str("</body></html>\n");
    write_atomic(path, html.as_bytes())
}

/// `stride index`: one page showing the figures of result folders.
pub fn index(dirs: &[PathBuf], out: &Path) -> Result<()> {
    let mut figs = Vec::new();
    for dir in dirs {
        let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
            .with_context(|| format!("cannot list {}", dir.display()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "svg"))
            .collect();
        entries.sort();
        for svg in entries {
            let name = svg
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            let base = out.parent().unwrap_or(Path::new("."));
            let stem = svg.with_extension("");
            let abs = if stem.is_absolute() {
                stem
            } else {
                std::env::current_dir()?.join(stem)
            };
            let base_abs = if base.is_absolute() {
                base.to_path_buf()
            } else {
                std::env::current_dir()?.join(base)
            };
            let rel = abs
                .strip_prefix(&base_abs)
                .map(Path::to_path_buf)
                .unwrap_or(abs.clone());
            figs.push(Figure {
                stem: base.join(rel),
                caption: format!("{}: {name}", dir.display()),
            });
        }
    }
    write_index(out, "stride: figures", &figs)
}
