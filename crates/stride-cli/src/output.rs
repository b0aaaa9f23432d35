//! Output files, written atomically: the bytes go to a temporary file in the same folder
//! (its name carries the process id), which is then renamed over the target, so a killed run
//! leaves the old file or the new one, never half of one. A run's folder is built whole and
//! swapped into place ([`RunFolder`]); the files inside it are written directly, unflushed
//! ([`write_atomic`] says why).

mod float;

use std::io::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;

pub use float::push_f64;

/// Write `bytes` to `path` atomically: write a sibling temporary file, flush it to the disk
/// (`fsync`), rename it over `path`. After a crash or power cut `path` is then the old file
/// or the new one, complete.
///
/// A file of this process's staging folder ([`RunFolder`]) is written directly, without a
/// temporary file and without `fsync`: nobody sees the folder before it is renamed into
/// place whole, so a killed run never publishes part of a file, and the run's manifest
/// (`run.json`, written last) holds the SHA-256 of every file, so a set that a power cut
/// tore (a file or the manifest itself not on the disk) fails `stride verify` instead of
/// passing. A flush per file would buy that the new set survives a power cut intact, at
/// 1-10 ms per file (more for the 2 MB of `profile.csv`), for a set that the deterministic
/// solver writes again bit for bit; the figures, written by their backends, were never
/// flushed anyway.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    if in_staging_folder(path) {
        return std::fs::write(path, bytes)
            .with_context(|| format!("cannot write {}", path.display()));
    }
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty());
    if let Some(d) = dir {
        std::fs::create_dir_all(d).with_context(|| format!("cannot create {}", d.display()))?;
    }
    let tmp = temp_sibling(path, None);
    let result = (|| -> Result<()> {
        let mut f = std::fs::File::create(&tmp)
            .with_context(|| format!("cannot create {}", tmp.display()))?;
        f.write_all(bytes)
            .with_context(|| format!("cannot write {}", tmp.display()))?;
        f.sync_all()
            .with_context(|| format!("cannot flush {}", tmp.display()))?;
        std::fs::rename(&tmp, path)
            .with_context(|| format!("cannot rename {} to {}", tmp.display(), path.display()))
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Serialise `value` as pretty JSON (with a final newline) and write it atomically.
pub fn write_json<T: serde::Serialize>(path: &Path, value: &T) -> Result<()> {
    let mut text = serde_json::to_string_pretty(value).context("cannot serialise JSON")?;
    text.push('\n');
    write_atomic(path, text.as_bytes())
}

/// A CSV cell of free text (`None`: empty): always in double quotes, its commas and double
/// quotes replaced by spaces, so that any CSV reader takes it as one cell.
pub fn quoted_cell(text: Option<&str>) -> String {
    format!("\"{}\"", text.unwrap_or_default().replace(['"', ','], " "))
}

/// Append to `text` one row of `columns` cells written cell by cell by `cells`, and its
/// line end ([`Csv::row_with`], [`Csv::rows_with`]).
fn push_row(text: &mut String, columns: usize, cells: impl FnOnce(&mut CsvRow)) {
    let mut row = CsvRow { text, cells: 0 };
    cells(&mut row);
    debug_assert_eq!(row.cells, columns);
    row.text.push('\n');
}

/// Rows of a [`Csv`] formatted by one thread in [`Csv::rows_with`]: a row of numbers costs a
/// few thousand instructions, a hand-over to another thread about as much as ten.
const PARALLEL_ROWS: usize = 64;

/// A CSV table built in memory: a header and rows of numbers, written with full `f64`
/// round-trip precision (Rust's shortest representation).
#[derive(Debug, Clone, Default)]
pub struct Csv {
    text: String,
    columns: usize,
}

impl Csv {
    /// A table with these column names.
    pub fn new<S: AsRef<str>>(header: &[S]) -> Csv {
        let names: Vec<&str> = header.iter().map(AsRef::as_ref).collect();
        Csv {
            text: format!("{}\n", names.join(",")),
            columns: names.len(),
        }
    }

    /// Append one row; its length must match the header.
    pub fn row(&mut self, values: &[f64]) {
        self.row_with(|r| {
            for &v in values {
                r.num(v);
            }
        });
    }

    /// Append one row written cell by cell into the table's buffer by `cells` (no string
    /// per cell); the number of cells must match the header.
    pub fn row_with(&mut self, cells: impl FnOnce(&mut CsvRow)) {
        push_row(&mut self.text, self.columns, cells);
    }

    /// Append one row per item of `items`, each written cell by cell by `cells` as
    /// [`Csv::row_with`] writes one: the same text, formatted in parallel, a run of rows into
    /// one buffer per thread, the buffers appended in order.
    pub fn rows_with<T: Sync>(&mut self, items: &[T], cells: impl Fn(&mut CsvRow, &T) + Sync) {
        let columns = self.columns;
        let runs: Vec<String> = items
            .par_chunks(PARALLEL_ROWS)
            .map(|run| {
                let mut text = String::new();
                for item in run {
                    push_row(&mut text, columns, |row| cells(row, item));
                }
                text
            })
            .collect();
        self.text.reserve(runs.iter().map(String::len).sum());
        for run in runs {
            self.text.push_str(&run);
        }
    }

    /// Append one row of already formatted cells.
    pub fn row_text<S: AsRef<str>>(&mut self, cells: &[S]) {
        debug_assert_eq!(cells.len(), self.columns);
        let cells: Vec<&str> = cells.iter().map(AsRef::as_ref).collect();
        self.text.push_str(&cells.join(","));
        self.text.push('\n');
    }

    /// Write the table atomically.
    pub fn write(&self, path: &Path) -> Result<()> {
        write_atomic(path, self.text.as_bytes())
    }
}

/// One row of a [`Csv`] being written ([`Csv::row_with`]).
#[derive(Debug)]
pub struct CsvRow<'a> {
    text: &'a mut String,
    cells: usize,
}

impl CsvRow<'_> {
    fn separate(&mut self) {
        if self.cells > 0 {
            self.text.push(',');
        }
        self.cells += 1;
    }

    /// A number, in Rust's shortest positional representation that reads back (the text of
    /// `{v}`, written by [`push_f64`]).
    pub fn num(&mut self, v: f64) -> &mut Self {
        self.separate();
        push_f64(self.text, v);
        self
    }

    /// A number, or an empty cell for `None`.
    pub fn opt(&mut self, v: Option<f64>) -> &mut Self {
        match v {
            Some(v) => self.num(v),
            None => self.text(""),
        }
    }

    /// A cell of text (it must not hold a comma or a line break).
    pub fn text(&mut self, cell: &str) -> &mut Self {
        self.separate();
        self.text.push_str(cell);
        self
    }
}

/// The temporary sibling of `path` for this process: `.<name>.<pid>.tmp`, with `extension`
/// appended when given (a backend that picks the format by extension needs it last).
pub fn temp_sibling(path: &Path, extension: Option<&str>) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "output".to_string());
    let tmp = format!(".{name}.{}.tmp", std::process::id());
    path.with_file_name(match extension {
        Some(ext) => format!("{tmp}.{ext}"),
        None => tmp,
    })
}

/// The end of the name of this process's staging folders ([`RunFolder`]):
/// `.<name>.new-<pid>`.
fn staging_suffix() -> String {
    format!(".new-{}", std::process::id())
}

/// Whether `path` is in a staging folder of this process ([`staging_suffix`]).
fn in_staging_folder(path: &Path) -> bool {
    path.parent()
        .and_then(Path::file_name)
        .map(|d| d.to_string_lossy())
        .is_some_and(|d| d.starts_with('.') && d.ends_with(&staging_suffix()))
}

/// Times a run tries to put its folder in place when concurrent runs keep replacing it.
pub const SWAP_ATTEMPTS: usize = 16;

/// The output folder of one run (`stride solve --out`), built whole and swapped into place.
///
/// The run writes every file into a fresh staging folder beside the target (same parent,
/// `.<name>.new-<pid>`), then (1) renames the previous folder aside (`.<name>.old-<pid>-<k>`)
/// and (2) renames the staging folder to the target, and removes the old one. Both renames
/// are atomic, so the target is at every moment the previous complete set or the new one;
/// a run killed before (1) leaves the previous set in place, one killed between (1) and (2)
/// leaves no target but both complete sets beside it ([`interrupted_sets`] finds them). A
/// concurrent run that put its own set in between (1) and (2) makes rename (2) fail (the
/// target exists): the run then moves that set aside too and tries again, so that one
/// complete set ends at the target. On any error before the swap the staging folder is
/// removed (with any parent folder the run created): nothing is left.
#[derive(Debug)]
pub struct RunFolder {
    target: PathBuf,
    parent: PathBuf,
    name: String,
}

impl RunFolder {
    /// The output folder `target`: refused if it exists and is not a folder, or a folder
    /// that is neither empty nor a stride result (no `marker` file in it). Creates nothing.
    pub fn claim(target: &Path, marker: &str) -> Result<RunFolder> {
        let name = target
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .with_context(|| format!("cannot create {}: no folder name", target.display()))?;
        let parent = target
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."))
            .to_path_buf();
        if target.exists() {
            let mut entries = std::fs::read_dir(target)
                .with_context(|| format!("cannot create {}: not a folder", target.display()))?;
            if entries.next().is_some() && !target.join(marker).is_file() {
                bail!(
                    "--out {} exists and is not a stride result folder (it has files but no {marker}); \
                     choose another folder or empty it",
                    target.display()
                );
            }
        }
        Ok(RunFolder {
            target: target.to_path_buf(),
            parent,
            name,
        })
    }

    /// The staging folder of this process.
    fn staging(&self) -> PathBuf {
        self.parent
            .join(format!(".{}{}", self.name, staging_suffix()))
    }

    /// Build the run's files with `fill` in a fresh staging folder, then swap it into place
    /// (type documentation). On an error of `fill` nothing is left behind.
    pub fn build<T>(&self, fill: impl FnOnce(&Path) -> Result<T>) -> Result<T> {
        let created = create_parents(&self.parent)
            .with_context(|| format!("cannot create {}", self.target.display()))?;
        let staging = self.staging();
        let result = (|| {
            if staging.exists() {
                // Left by a killed run of a process with the same id: never a live run's.
                std::fs::remove_dir_all(&staging)
                    .with_context(|| format!("cannot remove {}", staging.display()))?;
            }
            std::fs::create_dir(&staging)
                .with_context(|| format!("cannot create {}", staging.display()))?;
            let value = fill(&staging)?;
            self.swap(&staging)?;
            Ok(value)
        })();
        if result.is_err() {
            let _ = std::fs::remove_dir_all(&staging);
            for dir in created.iter().rev() {
                let _ = std::fs::remove_dir(dir);
            }
        }
        result
    }

    /// Rename the target aside, the staging folder in, and remove what was set aside.
    fn swap(&self, staging: &Path) -> Result<()> {
        let pid = std::process::id();
        let mut aside = Vec::new();
        for attempt in 0..SWAP_ATTEMPTS {
            let old = self
                .parent
                .join(format!(".{}.old-{pid}-{attempt}", self.name));
            match std::fs::rename(&self.target, &old) {
                Ok(()) => aside.push(old),
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                Err(e) => {
                    return Err(e)
                        .with_context(|| format!("cannot move {} aside", self.target.display()))
                }
            }
            match std::fs::rename(staging, &self.target) {
                Ok(()) => {
                    for old in aside.iter().chain(&self.stale_sets()) {
                        let _ = std::fs::remove_dir_all(old);
                    }
                    return Ok(());
                }
                // Not a concurrent run's set in the way: put the last set back, give up.
                Err(e) if !self.target.exists() => {
                    if let Some(old) = aside.last() {
                        let _ = std::fs::rename(old, &self.target);
                    }
                    return Err(e).with_context(|| {
                        format!(
                            "cannot rename {} to {}",
                            staging.display(),
                            self.target.display()
                        )
                    });
                }
                // Another run put its set in place meanwhile: move it aside too.
                Err(_) => {}
            }
        }
        bail!(
            "cannot put {} in place: other runs replaced it {SWAP_ATTEMPTS} times",
            self.target.display()
        )
    }

    /// Earlier sets moved aside by runs killed between their two renames (now obsolete:
    /// a complete set is in place).
    fn stale_sets(&self) -> Vec<PathBuf> {
        let prefix = format!(".{}.old-", self.name);
        siblings(&self.parent, &[prefix.as_str()])
    }
}

/// The folders in `parent` whose names start with one of `prefixes`.
fn siblings(parent: &Path, prefixes: &[&str]) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(parent) else {
        return Vec::new();
    };
    let mut out: Vec<PathBuf> = entries
        .filter_map(|e| e.ok())
        .filter(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            prefixes.iter().any(|p| name.starts_with(p)) && e.path().is_dir()
        })
        .map(|e| e.path())
        .collect();
    out.sort();
    out
}

/// Complete sets (with a `marker` file) that runs interrupted between their two renames, or
/// still running, left beside `target`: the previous set (`.<name>.old-*`) and the new one
/// (`.<name>.new-*`).
pub fn interrupted_sets(target: &Path, marker: &str) -> Vec<PathBuf> {
    let Some(name) = target.file_name().map(|n| n.to_string_lossy().into_owned()) else {
        return Vec::new();
    };
    let parent = target
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let (old, new) = (format!(".{name}.old-"), format!(".{name}.new-"));
    siblings(parent, &[old.as_str(), new.as_str()])
        .into_iter()
        .filter(|d| d.join(marker).is_file())
        .collect()
}

/// Create `dir` and its missing ancestors; returns those created, outermost first.
fn create_parents(dir: &Path) -> std::io::Result<Vec<PathBuf>> {
    let missing: Vec<PathBuf> = dir
        .ancestors()
        .take_while(|a| !a.as_os_str().is_empty() && !a.exists())
        .map(Path::to_path_buf)
        .collect();
    std::fs::create_dir_all(dir)?;
    Ok(missing.into_iter().rev().collect())
}

/// A progress bar of `len` items counted as `unit` ("solves", "step lengths") on a terminal
/// standard error, hidden otherwise.
pub fn progress_bar(len: usize, unit: &str) -> ProgressBar {
    use std::io::IsTerminal as _;
    let bar = if std::io::stderr().is_terminal() {
        ProgressBar::new(len as u64)
    } else {
        ProgressBar::hidden()
    };
    let template = format!("{{bar:40}} {{pos}}/{{len}} {unit}  {{elapsed_precise}}  {{msg}}");
    bar.set_style(
        ProgressStyle::with_template(&template).unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rows formatted in parallel runs are the text of the same rows appended one by one, in
    /// order, for a table of many runs whose rows differ in length.
    #[test]
    fn rows_formatted_in_parallel_are_those_appended_one_by_one() {
        let items: Vec<(f64, usize)> = (0..1000)
            .map(|k| ((k as f64).sqrt() * 1e-3 - 0.01, k % 7))
            .collect();
        let cells = |row: &mut CsvRow, &(x, n): &(f64, usize)| {
            row.num(x).num(-x * 1e6).text(&"ab".repeat(n));
        };
        let mut one_by_one = Csv::new(&["x", "y", "note"]);
        for item in &items {
            one_by_one.row_with(|row| cells(row, item));
        }
        let mut parallel = Csv::new(&["x", "y", "note"]);
        parallel.rows_with(&items, cells);
        assert_eq!(parallel.text, one_by_one.text);
        assert_eq!(parallel.text.lines().count(), items.len() + 1);
    }
}
