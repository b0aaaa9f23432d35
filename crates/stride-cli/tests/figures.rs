//! The figures and pages as written: Example 1 solved with its figures, a 3 x 2 x 2 sweep
//! grid, and `stride index` over both. Each SVG holds the legend of what it draws, each page
//! captions its figures "Fig. N — ..." (never a file name), a grid sweep draws one line per
//! `(s_c, mu)`, and the sweep's page lists every point of `sweep.json`.

#![allow(clippy::unwrap_used)]

mod common;

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use common::{scratch, stderr, stride, svg_texts, sweep_example1};
use serde_json::Value;

/// Example 1 solved with its figures, once for every test of this file.
fn example1() -> &'static PathBuf {
    static RUN: OnceLock<PathBuf> = OnceLock::new();
    RUN.get_or_init(|| {
        let dir = scratch("figures-solve").join("example1");
        let out = stride(&[
            "solve",
            "--robot",
            "data/robots/table2.json",
            "--gait",
            "data/gaits/example1.json",
            "--out",
            dir.to_str().unwrap(),
        ]);
        assert!(out.status.success(), "{}", stderr(&out));
        dir
    })
}

/// The grid of the README's `--s-c 0.7,0.8 --mu 0.2,0.3`, three step lengths each (all
/// certified), without refinement.
fn grid_sweep() -> &'static PathBuf {
    static RUN: OnceLock<PathBuf> = OnceLock::new();
    RUN.get_or_init(|| {
        let dir = scratch("figures-sweep").join("sweep");
        let out = sweep_example1(
            &dir,
            &[
                "--from",
                "0.3",
                "--to",
                "0.4",
                "--count",
                "3",
                "--s-c",
                "0.7,0.8",
                "--mu",
                "0.2,0.3",
                "--no-refine",
            ],
        );
        assert!(out.status.success(), "{}", stderr(&out));
        dir
    })
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The `(stroke, point count)` of every `<polyline>` of an SVG.
fn polylines(svg: &str) -> Vec<(String, usize)> {
    let attr = |tag: &str, name: &str| {
        let start = tag.find(&format!(" {name}=\""))? + name.len() + 3;
        Some(tag[start..].split('"').next()?.to_string())
    };
    svg.split("<polyline")
        .skip(1)
        .filter_map(|t| {
            let tag = t.split_once("/>")?.0;
            let n = attr(tag, "points")?.split_whitespace().count();
            Some((attr(tag, "stroke")?, n))
        })
        .collect()
}

/// The texts between `<open ...>` and `</close>` in `html`.
fn elements(html: &str, open: &str, close: &str) -> Vec<String> {
    html.split(&format!("<{open}"))
        .skip(1)
        .filter_map(|t| Some(t.split_once('>')?.1.split_once(close)?.0.to_string()))
        .collect()
}

/// Assert that each caption reads "Fig. N — ..." and names no file.
fn assert_captions(page: &str, captions: &[String]) {
    assert!(!captions.is_empty(), "{page}: no caption");
    for c in captions {
        assert!(c.starts_with("Fig. ") && c.contains(" — "), "{page}: {c:?}");
        assert!(
            !c.contains(".svg") && !c.contains("fig0") && !c.contains("fig1"),
            "{page}: a file name in {c:?}"
        );
    }
}

#[test]
fn each_figure_of_a_solve_carries_its_legend() {
    let dir = example1();
    let legends: [(&str, &[&str]); 5] = [
        (
            "fig09_phase_plane",
            &[
                "NFB sdot_max(s)",
                "lower boundary sdot_min(s)",
                "minimum-time solution",
                "switching-curve branches",
                "end branch, to sdot(1)",
                "critical points",
                "switch points",
            ],
        ),
        (
            "fig14_normal_forces",
            &[
                "total",
                "stance heel",
                "stance toe",
                "front (swing) heel",
                "weight m g",
            ],
        ),
        (
            "fig17_saturation",
            &[
                "single support (SSP)",
                "double support (DSP)",
                "SSP: stance ankle torque",
            ],
        ),
        (
            "fig18_stick_diagram",
            &["single support (SSP)", "double support (DSP)", "ground"],
        ),
        (
            "fig11_ankle_torques",
            &["limit ±70 N m", "heel strike (DSP begins)"],
        ),
    ];
    for (name, labels) in legends {
        let texts = svg_texts(&read(&dir.join(format!("{name}.svg"))));
        for label in labels {
            assert!(
                texts.iter().any(|t| t == label),
                "{name}.svg has no text {label:?}: {texts:?}"
            );
        }
    }
    let fig17 = svg_texts(&read(&dir.join("fig17_saturation.svg")));
    assert!(
        !fig17.iter().any(|t| t == "8" || t == "8.0"),
        "Fig. 17 numbers its rows: {fig17:?}"
    );
}

#[test]
fn the_page_of_a_solve_captions_every_figure() {
    let dir = example1();
    let html = read(&dir.join("index.html"));
    let captions = elements(&html, "figcaption", "</figcaption>");
    assert_captions("index.html", &captions);
    let svgs = std::fs::read_dir(dir)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .path()
                .extension()
                .is_some_and(|x| x == "svg")
        })
        .count();
    assert_eq!(captions.len(), svgs);
    let numbers: BTreeSet<String> = captions
        .iter()
        .map(|c| c.split(' ').nth(1).unwrap().to_string())
        .collect();
    assert_eq!(numbers.len(), svgs, "two captions with one number");
}

#[test]
fn a_grid_sweep_draws_one_line_per_series_with_a_legend() {
    let svg = read(&grid_sweep().join("speed_vs_step_length.svg"));
    // The lines through the three step lengths of each (s_c, mu); a legend glyph has two
    // points.
    let lines: Vec<(String, usize)> = polylines(&svg).into_iter().filter(|l| l.1 >= 3).collect();
    assert_eq!(lines.len(), 4, "{lines:?}");
    assert!(lines.iter().all(|l| l.1 == 3), "{lines:?}");
    let colours: BTreeSet<&String> = lines.iter().map(|l| &l.0).collect();
    assert_eq!(colours.len(), 4, "{lines:?}");
    let texts = svg_texts(&svg);
    for s_c in ["0.7", "0.8"] {
        for mu in ["0.2", "0.3"] {
            let label = format!("s_c = {s_c}, mu = {mu}");
            assert!(
                texts.contains(&label),
                "no legend entry {label:?}: {texts:?}"
            );
        }
    }
}

#[test]
fn the_page_of_a_sweep_lists_every_point() {
    let dir = grid_sweep();
    let html = read(&dir.join("index.html"));
    assert_captions(
        "sweep index.html",
        &elements(&html, "figcaption", "</figcaption>"),
    );
    assert!(html.contains("src=\"speed_vs_step_length.svg\""));
    let swept: Value = serde_json::from_str(&read(&dir.join("sweep.json"))).unwrap();
    let points = swept["points"].as_array().unwrap();
    let rows: Vec<Vec<f64>> = elements(&html, "tr", "</tr>")
        .iter()
        .filter(|r| r.contains("<td>"))
        .map(|r| {
            elements(r, "td", "</td>")
                .iter()
                .take(3)
                .map(|c| c.parse().unwrap())
                .collect()
        })
        .collect();
    assert_eq!(rows.len(), points.len());
    for (row, p) in rows.iter().zip(points) {
        let want = [&p["step_length_m"], &p["s_c"], &p["mu"]].map(|v| v.as_f64().unwrap());
        for (got, want) in row.iter().zip(want) {
            assert!((got - want).abs() <= 1e-12 * want.abs(), "{row:?} for {p}");
        }
    }
}

#[test]
fn the_index_of_several_folders_captions_and_links_them() {
    let out = scratch("figures-index").join("index.html");
    let run = stride(&[
        "index",
        "--out",
        out.to_str().unwrap(),
        example1().to_str().unwrap(),
        grid_sweep().to_str().unwrap(),
    ]);
    assert!(run.status.success(), "{}", stderr(&run));
    let html = read(&out);
    let captions = elements(&html, "figcaption", "</figcaption>");
    assert_captions("stride index", &captions);
    assert_eq!(captions.len(), 11, "Figs. 9-18 and 19");
    assert!(captions.iter().any(|c| c.starts_with("Fig. 19 — ")));
    let sweep_page = grid_sweep().join("index.html");
    assert!(
        html.contains(&format!("href=\"{}\"", sweep_page.display())),
        "no link to the sweep's page"
    );
}
