//! `stride verify`: the independent certificate of a solution folder.

use std::path::Path;

use anyhow::{bail, Context, Result};
use serde::Serialize;
use stride_biped::simulate::SUBSTEPS;
use stride_biped::verify::run::read_stamped;
use stride_biped::verify::{
    self, check_folder, ExportSpacing, FolderCheck, Manifest, Profile, RunId, SolvedInputs,
    SummaryRecord, MANIFEST,
};
use stride_biped::{simulate, Simulation, Status, Verification};
use stride_dynamics::Robot;
use stride_gait::{GaitSpec, StepTerms};

use super::StatusExit;
use crate::output::interrupted_sets;

/// A solution that `stride verify` does not certify: a check failed.
#[derive(Debug)]
pub struct VerificationFailed;

impl std::fmt::Display for VerificationFailed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("verification failed: a check failed (see above)")
    }
}

impl std::error::Error for VerificationFailed {}

/// A time series certified in memory ([`verify::verify`]) before it was written.
pub(crate) struct Certified<'a> {
    /// The series as exported.
    pub profile: Profile,
    /// Its certificate.
    pub verification: &'a Verification,
    /// Its forward simulation, when it was run beside the writing of the files (`None`:
    /// not run, or it failed and the file's rows are simulated instead).
    pub simulation: Option<Simulation>,
}

/// The time series of the file `profile` (a `profile.csv`).
pub(crate) fn read_series(profile: &Path) -> Result<Profile> {
    Profile::from_csv_str(&read_text(profile)?).with_context(|| profile.display().to_string())
}

/// The time series of the file `profile` ([`read_series`]) and the SHA-256 of its bytes as
/// read ([`verify::sha256::sha256_hex`], the digest its run's manifest records), computed
/// beside the parsing.
pub(crate) fn read_series_hashed(profile: &Path) -> Result<(Profile, String)> {
    let text = read_text(profile)?;
    let (series, digest) = rayon::join(
        || Profile::from_csv_str(&text),
        || verify::sha256::sha256_hex(text.as_bytes()),
    );
    Ok((
        series.with_context(|| profile.display().to_string())?,
        digest,
    ))
}

/// The text of the file `path`.
fn read_text(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))
}

/// The certificate of the whole solution and the forward simulation of the time series
/// `series` read from a `profile.csv` ([`read_series`]) against its `summary`, as `stride
/// verify` computes them. When the file reads back bit for bit to a series already
/// certified in memory (`known`), that certificate is the file's (it is a function of the
/// rows alone) and only the whole-step check is added, and so is its forward simulation if
/// it has one; otherwise the file's rows are checked and simulated.
pub(crate) fn check(
    robot: &Robot,
    gait: StepTerms,
    series: &Profile,
    summary: &SummaryRecord,
    spacing: &ExportSpacing,
    known: Option<&Certified>,
) -> Result<(Verification, Simulation)> {
    let same = known.filter(|k| k.profile == *series);
    let v = match same {
        Some(k) => verify::with_whole_step(k.verification.clone(), &series.rows, summary, spacing),
        None => verify::verify_step(robot, gait, series, summary, spacing)?,
    };
    let sim = match same.and_then(|k| k.simulation.clone()) {
        Some(sim) => sim,
        None => simulate(robot, gait, series, SUBSTEPS)?,
    };
    Ok((v, sim))
}

/// The whole-step check for people: where the series starts and ends, its largest interval,
/// and each defect.
pub(super) fn whole_step_report(v: &Verification) -> String {
    let Some(w) = &v.whole_step else {
        return String::new();
    };
    let mut out = format!(
        "  whole step: from s = {}, t = {} s to s = {}, t = {:.6} s (summary: T = {}), {} pieces, \
         largest interval {:.3e} in s (export's {:.3e})\n",
        w.first.s,
        w.first.t,
        w.last.s,
        w.last.t,
        w.step_time_s
            .map_or_else(|| "none".to_string(), |t| format!("{t:.6} s")),
        w.pieces,
        w.largest_ds,
        w.ds_limit
    );
    for d in &w.defects {
        out.push_str(&format!("    {d}\n"));
    }
    if w.more_defects > 0 {
        out.push_str(&format!("    and {} more\n", w.more_defects));
    }
    out
}

/// The folder check for people.
pub(super) fn folder_report(f: &FolderCheck) -> String {
    let mut out = format!("  files: {} of run {} ({MANIFEST})", f.files, f.run_id);
    if f.passed {
        out.push_str(", every file of the folder written by it\n");
    } else {
        out.push('\n');
        for p in &f.problems {
            out.push_str(&format!("    {p}\n"));
        }
    }
    out
}

/// The certificate for people: one line per kind with its threshold, then the simulation
/// and the whole step.
pub(crate) fn report(v: &Verification, sim: &Simulation) -> String {
    let mut out = checks_report(v, (verify::CONTACT_THRESHOLD, "the leg length or m g"));
    out.push_str(&format!(
        "  forward simulation (open loop, torques linear in time): hip drift {:.2e} m at the end, \
         largest {:.2e} m at t = {:.4} s; contact forces within {:.1e} N of the plan's \
         (least normal force and largest friction excess, simulated against planned)\n",
        sim.hip_drift_end_m,
        sim.hip_drift_max_m,
        sim.hip_drift_max_t,
        (sim.min_normal_force_n - sim.planned_min_normal_force_n)
            .abs()
            .max((sim.friction_excess_n - sim.planned_friction_excess_n).abs()),
    ));
    out.push_str(&whole_step_report(v));
    out
}

/// The checks of the certificate for people: one line per kind with its threshold, the
/// contacts' threshold and scale being `contacts`.
pub(super) fn checks_report(v: &Verification, contacts: (f64, &str)) -> String {
    let e = &v.equations_of_motion;
    let kind = |name: &str, x: &stride_biped::verify::Violation, limit: f64, scale: &str| {
        // Where the largest value sits is named only when it breaks the threshold: a
        // round-off value within it ("1e-16 below the ground") is no finding.
        let at = if x.max > limit {
            format!(" ({} at t = {:.4} s)", x.at, x.t)
        } else {
            String::new()
        };
        format!(
            "  {name}: {:.1e} of {scale}{at}; threshold {limit:.0e}\n",
            x.max
        )
    };
    let mut out = format!(
        "independent check of {} samples (largest interval {:.3} ms):\n",
        v.samples,
        v.max_interval_s * 1e3
    );
    out.push_str(&format!(
        "  equations of motion (relative to |G(q)|): typical {:.1e}, worst {:.1e} at t = {:.4} s\n",
        e.typical, e.max, e.t
    ));
    out.push_str(&format!(
        "    resolution (interval doubled): typical {:.1e}, worst row {:.1e}; typical residual at h, 2h, 4h: {:.1e}, {:.1e}, {:.1e}\n",
        e.resolution, e.resolution_max, e.halving[0], e.halving[1], e.halving[2]
    ));
    out.push_str(&format!(
        "    not explained by the resolution: {:.1e} at t = {:.4} s; thresholds {:.0e} (worst), {:.0e} (typical)\n",
        e.unexplained,
        e.unexplained_t,
        verify::EOM_THRESHOLD,
        verify::EOM_TYPICAL_THRESHOLD
    ));
    out.push_str(&kind(
        "torque limits",
        &v.torque_limits,
        verify::INEQUALITY_THRESHOLD,
        "the limit",
    ));
    out.push_str(&kind(
        "normal forces",
        &v.normal_forces,
        verify::INEQUALITY_THRESHOLD,
        "m g",
    ));
    out.push_str(&kind(
        "friction cones",
        &v.friction,
        verify::INEQUALITY_THRESHOLD,
        "m g",
    ));
    out.push_str(&kind("contacts", &v.contacts, contacts.0, contacts.1));
    out
}

/// The verdict line: certified, or the checks that failed.
pub(crate) fn verdict(v: &Verification, folder: Option<&FolderCheck>) -> String {
    let mut failed: Vec<String> = v
        .failed
        .iter()
        .map(|c| serde_json::to_value(c).map_or_else(|_| format!("{c:?}"), |x| x.to_string()))
        .collect();
    if folder.is_some_and(|f| !f.passed) {
        failed.push("\"files\"".to_string());
    }
    if failed.is_empty() {
        "  certified: every check passed\n".to_string()
    } else {
        format!("  NOT CERTIFIED: failed {}\n", failed.join(", "))
    }
}

/// `verify.json`-like output of `stride verify` on standard output, with the forward
/// simulation `S` of the robot's kind.
#[derive(Debug, Serialize)]
struct VerifyOutput<'a, S> {
    verification: &'a Verification,
    files: &'a FolderCheck,
    forward_simulation: &'a S,
    certified: bool,
}

/// What every run folder has besides its time series: the manifest, the summary and the
/// check of its files against the manifest.
pub(super) struct RunFiles {
    /// `run.json`.
    pub manifest: Manifest,
    /// What `stride verify` reads of `summary.json`.
    pub summary: SummaryRecord,
    /// Every file against the manifest.
    pub folder: FolderCheck,
}

impl RunFiles {
    /// Read the manifest and the summary of the run in `dir` and check its files.
    pub(super) fn read(dir: &Path) -> Result<RunFiles> {
        let manifest_path = dir.join(MANIFEST);
        let manifest = Manifest::from_json_str(
            &read(&manifest_path, "written by `stride solve`")?,
            &manifest_path.display().to_string(),
        )?;
        let summary_path = dir.join("summary.json");
        let (_, summary): (RunId, SummaryRecord) = read_stamped(
            &read(&summary_path, "written by `stride solve`")?,
            &summary_path.display().to_string(),
        )?;
        let folder = check_folder(dir, &manifest)?;
        Ok(RunFiles {
            manifest,
            summary,
            folder,
        })
    }

    /// The status of a run that found no step (infeasible or unbounded), whose folder has
    /// no time series to check ([`no_time_series`]).
    pub(super) fn without_step(&self) -> Option<Status> {
        self.summary
            .status
            .filter(|s| matches!(s, Status::Infeasible | Status::Unbounded))
    }

    /// Print the report `report` of the time series' certificate `v` with the folder check
    /// and the verdict on standard error, the JSON on standard output (with the forward
    /// simulation `sim`); [`VerificationFailed`] unless every check passed.
    pub(super) fn finish<S: Serialize>(
        &self,
        v: &Verification,
        report: &str,
        sim: &S,
    ) -> Result<()> {
        let folder = &self.folder;
        eprint!("{report}{}", folder_report(folder));
        eprint!("{}", verdict(v, Some(folder)));
        let certified = v.passed && folder.passed;
        crate::print_json(&VerifyOutput {
            verification: v,
            files: folder,
            forward_simulation: sim,
            certified,
        })?;
        if certified {
            Ok(())
        } else {
            Err(VerificationFailed.into())
        }
    }
}

/// `stride verify DIR`: the certificate of the solution in `DIR` — `profile.csv` for the
/// robot and gait of `DIR/inputs.json` (or the files given instead), or a tree robot's
/// `trajectory.csv` ([`super::verify_tree`]), against `summary.json`, every file checked
/// against `run.json`. Prints the report on standard error and the figures as JSON on
/// standard output; fails with [`VerificationFailed`] when a check fails, with another
/// error when a file cannot be read.
pub fn verify_dir(dir: &Path, robot: Option<&Path>, gait: Option<&Path>) -> Result<()> {
    if !dir.is_dir() {
        bail!("{}", missing_folder(dir));
    }
    if super::verify_tree::is_tree_run(dir, robot) {
        return super::verify_tree::verify_tree_dir(dir, robot, gait);
    }
    let (robot, gait) = inputs(dir, robot, gait)?;
    let run = RunFiles::read(dir)?;
    if let Some(status) = run.without_step() {
        return no_time_series(status, &run.folder);
    }
    let (v, sim) = check(
        &robot,
        gait,
        &read_series(&dir.join("profile.csv"))?,
        &run.summary,
        &run.manifest.export,
        None,
    )?;
    run.finish(&v, &report(&v, &sim), &sim)
}

/// `stride verify` of a run that found no step (infeasible or unbounded): there is no time
/// series to certify, so only the folder is checked; the exit is that of the status (3 or
/// 4) when every file belongs to the run, else [`VerificationFailed`].
pub(super) fn no_time_series(status: Status, folder: &FolderCheck) -> Result<()> {
    eprintln!(
        "no time series to verify: the run's status is {status} (the reason is in \
         summary.json)"
    );
    eprint!("{}", folder_report(folder));
    if folder.passed {
        Err(StatusExit { status }.into())
    } else {
        eprintln!("  NOT CERTIFIED: failed \"files\"");
        Err(VerificationFailed.into())
    }
}

/// The text of `path`, or an error that says what the file is.
pub(super) fn read(path: &Path, what: &str) -> Result<String> {
    std::fs::read_to_string(path)
        .with_context(|| format!("cannot read {} ({what})", path.display()))
}

/// The robot and gait to check against: the files given, else those of `DIR/inputs.json`.
fn inputs(dir: &Path, robot: Option<&Path>, gait: Option<&Path>) -> Result<(Robot, StepTerms)> {
    let inputs_path = dir.join("inputs.json");
    let saved = if robot.is_some() && gait.is_some() {
        None
    } else {
        let text = read(
            &inputs_path,
            "written by `stride solve`; or pass --robot and --gait",
        )?;
        Some(SolvedInputs::from_run_json(&text, &inputs_path.display().to_string())?.1)
    };
    let robot = match (robot, &saved) {
        (Some(p), _) => Robot::from_path(p)?,
        (None, Some(s)) => s.robot.clone(),
        (None, None) => bail!("no robot: pass --robot"),
    };
    let gait = match (gait, &saved) {
        (Some(p), _) => GaitSpec::from_path(p)?.terms(),
        (None, Some(s)) => s.gait.terms(),
        (None, None) => bail!("no gait: pass --gait"),
    };
    Ok((robot, gait))
}

/// Why `dir` is not there, with the complete sets an interrupted `stride solve` left beside
/// it.
fn missing_folder(dir: &Path) -> String {
    let sets = interrupted_sets(dir, MANIFEST);
    if sets.is_empty() {
        return format!("{} is not a folder", dir.display());
    }
    let list: Vec<String> = sets.iter().map(|s| s.display().to_string()).collect();
    format!(
        "{} is not a folder; a `stride solve` into it was interrupted between its two renames \
         (or is running) and left complete sets beside it: {} (`.old-*` the previous run, \
         `.new-*` the new one; verify either, or solve again)",
        dir.display(),
        list.join(", ")
    )
}
