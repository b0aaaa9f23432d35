//! One folder is one run: every file a run writes is recorded in its manifest
//! ([`MANIFEST`], `run.json`) by its SHA-256, under the run's id; each JSON file also carries
//! the id as its first key ([`RUN_ID_KEY`]). The CSV files stay plain tables that any reader
//! reads; they belong to the run by their digests in the manifest.
//!
//! [`check_folder`] finds what does not belong: a listed file missing or changed since the
//! run wrote it, a file the run did not write (left by an earlier run or added later), a
//! JSON file of another run.

use std::collections::BTreeMap;
use std::fmt;
use std::path::Path;

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use super::sha256::sha256_hex;
use super::whole::ExportSpacing;
use super::VerifyError;

/// The manifest's file name.
pub const MANIFEST: &str = "run.json";

/// The key of the run id in every JSON file of a run.
pub const RUN_ID_KEY: &str = "run_id";

/// Hexadecimal digits of a run id (the first 64 bits of a SHA-256).
pub const RUN_ID_DIGITS: usize = 16;

/// The id of a run: the first [`RUN_ID_DIGITS`] hexadecimal digits of the SHA-256 of the
/// run's request (the program's version, its inputs and every option that shapes its
/// output). Runs of one request by one program have one id and, the solver being
/// deterministic, write the same bytes; runs of different requests have different ids.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(transparent)]
pub struct RunId(pub String);

impl RunId {
    /// The id of the run asked for by `request`, a complete text rendering of it.
    pub fn of_request(request: &str) -> RunId {
        RunId(sha256_hex(request.as_bytes())[..RUN_ID_DIGITS].to_string())
    }
}

impl fmt::Display for RunId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

/// A JSON file of a run: `{"run_id": ..., <the keys of body>}`.
#[derive(Debug, Serialize)]
pub struct Stamped<'a, T> {
    /// The run.
    pub run_id: &'a RunId,
    /// The file's own content (an object).
    #[serde(flatten)]
    pub body: &'a T,
}

/// Parse a JSON file of a run: its run id and the rest of its object as `T` (which may deny
/// unknown keys: the run id is taken out first). `origin` names the file in errors.
pub fn read_stamped<T: DeserializeOwned>(
    text: &str,
    origin: &str,
) -> Result<(RunId, T), VerifyError> {
    let err = |message: String| VerifyError::Inputs {
        origin: origin.to_string(),
        message,
    };
    let mut value: serde_json::Value =
        serde_json::from_str(text).map_err(|e| err(e.to_string()))?;
    let id = value
        .as_object_mut()
        .and_then(|o| o.remove(RUN_ID_KEY))
        .ok_or_else(|| {
            err(format!(
                "no `{RUN_ID_KEY}`: not written by this version of `stride solve`"
            ))
        })?;
    let id: RunId = serde_json::from_value(id).map_err(|e| err(format!("{RUN_ID_KEY}: {e}")))?;
    let body = T::deserialize(value).map_err(|e| err(e.to_string()))?;
    Ok((id, body))
}

/// The manifest of a run (`run.json`): its id, the program that wrote it, how densely the
/// time series samples the path, and the SHA-256 of every other file of the run by name.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// The run.
    pub run_id: RunId,
    /// Name and version of the program that wrote the run.
    pub program: String,
    /// The export's sampling of the path (checked by the whole-step check).
    pub export: ExportSpacing,
    /// SHA-256 (lowercase hexadecimal) of each file of the run, by file name.
    pub files: BTreeMap<String, String>,
}

fn io_error(path: &Path, source: std::io::Error) -> VerifyError {
    VerifyError::Io {
        path: path.display().to_string(),
        source,
    }
}

/// The names of the entries of `dir` (files or not), sorted, without the manifest.
fn entries(dir: &Path) -> Result<Vec<String>, VerifyError> {
    let mut names = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(|e| io_error(dir, e))? {
        let entry = entry.map_err(|e| io_error(dir, e))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        if name != MANIFEST {
            names.push(name);
        }
    }
    names.sort();
    Ok(names)
}

impl Manifest {
    /// The manifest of the files now in `dir` (every entry but the manifest itself, each
    /// read and hashed).
    pub fn of_folder(
        dir: &Path,
        run_id: RunId,
        program: String,
        export: ExportSpacing,
    ) -> Result<Manifest, VerifyError> {
        Manifest::of_folder_with(dir, run_id, program, export, &BTreeMap::new())
    }

    /// [`Manifest::of_folder`], with the digests `known` of files of `dir` that their
    /// writer hashed as it read them back (name to [`sha256_hex`] of the bytes read): those
    /// files are not read again; every other entry is read and hashed.
    pub fn of_folder_with(
        dir: &Path,
        run_id: RunId,
        program: String,
        export: ExportSpacing,
        known: &BTreeMap<String, String>,
    ) -> Result<Manifest, VerifyError> {
        let mut files = BTreeMap::new();
        for name in entries(dir)? {
            let digest = match known.get(&name) {
                Some(digest) => digest.clone(),
                None => {
                    let path = dir.join(&name);
                    sha256_hex(&std::fs::read(&path).map_err(|e| io_error(&path, e))?)
                }
            };
            files.insert(name, digest);
        }
        Ok(Manifest {
            run_id,
            program,
            export,
            files,
        })
    }

    /// Parse `run.json` text; `origin` names the source in errors.
    pub fn from_json_str(text: &str, origin: &str) -> Result<Manifest, VerifyError> {
        serde_json::from_str(text).map_err(|e| VerifyError::Inputs {
            origin: origin.to_string(),
            message: e.to_string(),
        })
    }
}

/// A file of the folder that does not belong to the manifest's run.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum FileProblem {
    /// Listed in the manifest, not in the folder.
    Missing {
        /// File name.
        file: String,
    },
    /// Its bytes are not those the run wrote (another digest).
    Changed {
        /// File name.
        file: String,
    },
    /// In the folder, not written by the run (an earlier run's or anyone's file).
    Unlisted {
        /// File name.
        file: String,
    },
    /// A JSON file whose run id is not the manifest's (`None`: it has none).
    OtherRun {
        /// File name.
        file: String,
        /// Its run id.
        run_id: Option<RunId>,
    },
}

impl fmt::Display for FileProblem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FileProblem::Missing { file } => {
                write!(f, "{file} is listed in {MANIFEST} but missing")
            }
            FileProblem::Changed { file } => {
                write!(f, "{file} is not the file the run wrote (SHA-256 differs)")
            }
            FileProblem::Unlisted { file } => {
                write!(
                    f,
                    "{file} was not written by this run ({MANIFEST} does not list it)"
                )
            }
            FileProblem::OtherRun { file, run_id } => match run_id {
                Some(id) => write!(f, "{file} belongs to run {id}"),
                None => write!(f, "{file} has no `{RUN_ID_KEY}`"),
            },
        }
    }
}

/// The folder check: the manifest's run and every file that does not belong to it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FolderCheck {
    /// The manifest's run.
    pub run_id: RunId,
    /// Files the manifest lists.
    pub files: usize,
    /// What does not belong to the run.
    pub problems: Vec<FileProblem>,
    /// No problem.
    pub passed: bool,
}

/// The run id of a JSON file (`None` if it is not JSON or has none).
fn json_run_id(bytes: &[u8]) -> Option<RunId> {
    let value: serde_json::Value = serde_json::from_slice(bytes).ok()?;
    serde_json::from_value(value.get(RUN_ID_KEY)?.clone()).ok()
}

/// Check the folder `dir` against its `manifest`: every listed file present with its digest,
/// no other file, every JSON file carrying the manifest's run id.
pub fn check_folder(dir: &Path, manifest: &Manifest) -> Result<FolderCheck, VerifyError> {
    let mut problems = Vec::new();
    let present = entries(dir)?;
    for (name, digest) in &manifest.files {
        let path = dir.join(name);
        if !present.contains(name) {
            problems.push(FileProblem::Missing { file: name.clone() });
            continue;
        }
        let bytes = std::fs::read(&path).map_err(|e| io_error(&path, e))?;
        if &sha256_hex(&bytes) != digest {
            problems.push(FileProblem::Changed { file: name.clone() });
        }
        if name.ends_with(".json") {
            let id = json_run_id(&bytes);
            if id.as_ref() != Some(&manifest.run_id) {
                problems.push(FileProblem::OtherRun {
                    file: name.clone(),
                    run_id: id,
                });
            }
        }
    }
    for name in present {
        if !manifest.files.contains_key(&name) {
            problems.push(FileProblem::Unlisted { file: name });
        }
    }
    Ok(FolderCheck {
        run_id: manifest.run_id.clone(),
        files: manifest.files.len(),
        passed: problems.is_empty(),
        problems,
    })
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use super::*;

    /// A known digest stands for its file (it is not read again); every other file is read
    /// and hashed, so that with the true digests known the manifest is the one of the files.
    #[test]
    fn a_manifest_takes_the_known_digests_and_hashes_the_other_files() {
        let dir = std::env::temp_dir().join(format!("stride-manifest-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("a.csv"), "t,s\n0,0\n").unwrap();
        std::fs::write(dir.join("b.json"), "{}\n").unwrap();
        let spacing = ExportSpacing {
            solver_step: 0.002,
            refinement: 4,
        };
        let id = RunId::of_request("test");
        let manifest = |known: &[(&str, &str)]| {
            let known = known
                .iter()
                .map(|(n, d)| (n.to_string(), d.to_string()))
                .collect();
            Manifest::of_folder_with(&dir, id.clone(), "p".into(), spacing, &known).unwrap()
        };
        let all = Manifest::of_folder(&dir, id.clone(), "p".into(), spacing).unwrap();
        assert_eq!(all.files["a.csv"], sha256_hex(b"t,s\n0,0\n"));
        assert_eq!(manifest(&[("a.csv", &sha256_hex(b"t,s\n0,0\n"))]), all);
        let marked = manifest(&[("a.csv", "known")]);
        assert_eq!(marked.files["a.csv"], "known");
        assert_eq!(marked.files["b.json"], all.files["b.json"]);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
