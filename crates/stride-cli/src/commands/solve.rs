//! `stride solve`: one step solved, exported, checked and written.

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::{Mutex, PoisonError};

use anyhow::Result;
use stride_biped::simulate::SUBSTEPS;
use stride_biped::verify::run::Stamped;
use stride_biped::verify::{
    self, ExportSpacing, Manifest, Profile, RunId, SummaryRecord, VerifyError, MANIFEST,
};
use stride_biped::{Beside, Check, Simulation, Solution, SolveOptions, Status, Step, Summary};
use stride_biped::{Trajectory, Verification};
use stride_gait::projection::lambda_names;
use stride_phase::Boundary;

use super::index::write_index;
use super::verify::{check, read_series_hashed, report, verdict, Certified};
use super::StatusExit;
use crate::figures;
use crate::output::{write_json, Csv, RunFolder};
use crate::{Inputs, SolverArgs};

/// The file of the exported time series in a run folder.
const PROFILE: &str = "profile.csv";

/// The program that writes a run, as its manifest names it.
pub(crate) const PROGRAM: &str = concat!("stride ", env!("CARGO_PKG_VERSION"));

/// What one `stride solve` was asked for, and what identifies its output.
struct Run {
    id: RunId,
    spacing: ExportSpacing,
    draw: bool,
}

impl Run {
    /// The run of `step` with `options`, solved with the NI step `ni_step` (finer than the
    /// requested one when a coarser solve was not certified), drawing figures or not: its id
    /// is that of the program, the inputs and every option ([`RunId::of_request`]).
    fn new(step: &Step, options: &SolveOptions, ni_step: f64, draw: bool) -> Result<Run> {
        let inputs = serde_json::to_string(&verify::inputs_of(step))?;
        let request = format!("{PROGRAM}\n{inputs}\n{options:?}\nfigures: {draw}");
        Ok(Run {
            id: RunId::of_request(&request),
            spacing: ExportSpacing {
                solver_step: ni_step,
                refinement: verify::EXPORT_REFINEMENT,
            },
            draw,
        })
    }
}

/// The exported solution's certificate and forward simulation (none for an infeasible step).
type Checked = Option<(Verification, Simulation)>;

/// `stride solve`: the step solved, certified and exported in memory, every file written
/// into a fresh folder that replaces `out` whole ([`RunFolder`]); on any error nothing is
/// written. The series files are written, read back and simulated beside the independent
/// check of the series ([`stride_biped::solve_step_beside`]). A step that is not certified
/// ok ends in a [`StatusExit`] after its files are written.
pub fn solve(
    inputs: &Inputs,
    out: &Path,
    draw: bool,
    cross_check: bool,
    args: &SolverArgs,
) -> Result<()> {
    if super::tree::is_tree_robot(&inputs.files.robot) {
        return super::tree::solve(inputs, out, draw, cross_check, args);
    }
    let step = inputs.step_with(args.method())?;
    let options = args.options(cross_check)?;
    let folder = RunFolder::claim(out, MANIFEST)?;
    let started = std::time::Instant::now();
    let (sol, run, summary, checked, elapsed) = folder.build(|dir| {
        // The NI step of the last solve whose series files were written into `dir`: a
        // refined solve writes them again, and a solve that ends in the solver's error after
        // writing them leaves the previous answer returned with another's files.
        let last = Mutex::new(None);
        let beside = Beside {
            first: |_: &Solution, export: &Trajectory| simulated(&step, export),
            then: |sol: &Solution, export: &Trajectory| {
                *last.lock().unwrap_or_else(PoisonError::into_inner) = Some(sol.summary.ni_step);
                let run = Run::new(&step, &options, sol.summary.ni_step, draw)?;
                write_and_read(dir, &run, &step, sol, export)
            },
        };
        let (sol, beside) = stride_biped::solve_step_beside(&step, &options, beside)?;
        let elapsed = started.elapsed();
        let run = Run::new(&step, &options, sol.summary.ni_step, draw)?;
        let last = last.into_inner().unwrap_or_else(PoisonError::into_inner);
        let written = match beside {
            Some(((series, simulation), files)) if last == Some(sol.summary.ni_step) => Written {
                series,
                simulation,
                files: files?,
            },
            _ => series_files(dir, &run, &step, &sol, &sol.export)?,
        };
        let (summary, checked) = write_run(dir, &run, &step, &sol, written)?;
        Ok((sol, run, summary, checked, elapsed))
    })?;
    if sol.summary.ni_step < options.ni.step {
        eprintln!(
            "refined to ds = {:e}: with ds = {:e} the step was not certified or the solver failed",
            sol.summary.ni_step, options.ni.step
        );
    }
    console(&summary, &checked);
    close_report(elapsed, out, &run.id, summary.status)
}

/// The end of a solve's report: the time and the folder on stderr, then the status as the
/// last line of stdout; the status's exit ([`StatusExit`]) when it is not `ok`.
pub(super) fn close_report(
    elapsed: std::time::Duration,
    out: &Path,
    id: &RunId,
    status: Status,
) -> Result<()> {
    eprintln!(
        "solved in {:.1} ms; wrote {} (run {id})",
        elapsed.as_secs_f64() * 1e3,
        out.display(),
    );
    println!("status: {status}");
    StatusExit::of(status).map_or(Ok(()), |e| Err(e.into()))
}

/// Write the run of `step`, solved as `sol` with `options`, into the new folder `dir`: the
/// files of `stride solve` (figures if `draw`), so that `stride verify dir` checks it.
/// Returns the summary written.
pub(crate) fn write_solved(
    dir: &Path,
    step: &Step,
    options: &SolveOptions,
    sol: &Solution,
    draw: bool,
) -> Result<Summary> {
    let run = Run::new(step, options, sol.summary.ni_step, draw)?;
    std::fs::create_dir_all(dir)?;
    let written = series_files(dir, &run, step, sol, &sol.export)?;
    let (summary, _) = write_run(dir, &run, step, sol, written)?;
    Ok(summary)
}

/// The series files of a run as written ([`series_files`]).
struct Written {
    /// The exported series (`None`: there is none).
    series: Option<Profile>,
    /// The forward simulation of the exported series (`None` without one).
    simulation: Option<Result<Simulation, VerifyError>>,
    /// The files as written and read back.
    files: SeriesFiles,
}

/// The series files of a run as written and read back ([`write_and_read`]).
struct SeriesFiles {
    /// `profile.csv` as read back (`None` without a series).
    read: Option<Profile>,
    /// The digests of the files hashed as they were read back (`profile.csv`'s), for the
    /// manifest ([`Manifest::of_folder_with`]).
    digests: BTreeMap<String, String>,
}

/// The exported series `export` as a time series and its forward simulation (`None`
/// without a series). The simulation is the file's only if the series is certified in
/// memory and the file reads back to it (`write_run`).
type Simulated = (Option<Profile>, Option<Result<Simulation, VerifyError>>);

/// [`Simulated`] of `export`, a series of `step`.
fn simulated(step: &Step, export: &Trajectory) -> Simulated {
    let series = (!export.samples.is_empty()).then(|| Profile::from_trajectory(export));
    let simulate = |p| stride_biped::simulate(step.robot(), step.terms(), p, SUBSTEPS);
    let simulation = series.as_ref().map(simulate);
    (series, simulation)
}

/// The files of `run` in `dir` that hold the series `export` of `sol` (`write_series`),
/// and `profile.csv` read back and hashed (without a series, not read).
fn write_and_read(
    dir: &Path,
    run: &Run,
    step: &Step,
    sol: &Solution,
    export: &Trajectory,
) -> Result<SeriesFiles> {
    let profile_path = dir.join(PROFILE);
    write_series(dir, run, step, sol, export, &profile_path)?;
    if export.samples.is_empty() {
        return Ok(SeriesFiles {
            read: None,
            digests: BTreeMap::new(),
        });
    }
    let (read, digest) = read_series_hashed(&profile_path)?;
    Ok(SeriesFiles {
        read: Some(read),
        digests: BTreeMap::from([(PROFILE.to_string(), digest)]),
    })
}

/// The series files of `run` in `dir` ([`write_and_read`]) and the forward simulation of
/// the series ([`simulated`]), run while the files are written and read (it is the
/// longest: it starts first).
fn series_files(
    dir: &Path,
    run: &Run,
    step: &Step,
    sol: &Solution,
    export: &Trajectory,
) -> Result<Written> {
    let ((series, simulation), files) = rayon::join(
        || simulated(step, export),
        || write_and_read(dir, run, step, sol, export),
    );
    Ok(Written {
        series,
        simulation,
        files: files?,
    })
}

/// Write the remaining files of `run` into `dir` (the series files are `written`), the
/// manifest last; returns the summary written and the certificate of the time series as
/// written: the one certified in memory, with its forward simulation, where the file reads
/// back to that series (`check`); a series not certified in memory stands for nothing, and
/// the file's rows are then checked and simulated.
fn write_run(
    dir: &Path,
    run: &Run,
    step: &Step,
    sol: &Solution,
    written: Written,
) -> Result<(Summary, Checked)> {
    let mut summary = sol.summary.clone();
    let checked = if let (Some(series), Some(read)) = (written.series, written.files.read) {
        let record: SummaryRecord = serde_json::from_value(serde_json::to_value(&summary)?)?;
        let known = sol.summary.verification.as_ref().map(|v| Certified {
            profile: series,
            verification: v,
            simulation: written.simulation.and_then(Result::ok),
        });
        Some(check(
            step.robot(),
            step.terms(),
            &read,
            &record,
            &run.spacing,
            known.as_ref(),
        )?)
    } else {
        None
    };
    if let Some((v, sim)) = &checked {
        // The files as written must pass `stride verify` too (the whole step, the folder).
        if !v.passed && summary.status.is_ok() {
            summary.status = Status::CheckFailed {
                which: Check::IndependentCheck,
            };
        }
        summary.verification = Some(v.clone());
        summary.forward_simulation = Some(sim.clone());
    }
    write_json(
        &dir.join("summary.json"),
        &Stamped {
            run_id: &run.id,
            body: &summary,
        },
    )?;
    let figs = match run.draw {
        true => Some(figures::step_figures(dir, step, sol)?),
        false => None,
    };
    finish_folder(dir, figs, &run.id, run.spacing, &written.files.digests)?;
    Ok((summary, checked))
}

/// The files of `run` in `dir` before its check: `inputs.json`, `nfb.csv` and the series
/// `export` as `profile` (`dir/profile.csv`).
fn write_series(
    dir: &Path,
    run: &Run,
    step: &Step,
    sol: &Solution,
    export: &Trajectory,
    profile: &Path,
) -> Result<()> {
    write_json(
        &dir.join("inputs.json"),
        &Stamped {
            run_id: &run.id,
            body: &verify::inputs_of(step),
        },
    )?;
    nfb_csv(sol).write(&dir.join("nfb.csv"))?;
    profile_csv(export).write(profile)
}

/// The last files of a solve folder `dir`: the page of its figures `figs` (when drawn) and
/// the manifest of every file in it, of run `id` (the files in `digests` hashed already as
/// they were read back, [`Manifest::of_folder_with`]).
pub(super) fn finish_folder(
    dir: &Path,
    figs: Option<Vec<figures::Figure>>,
    id: &RunId,
    spacing: ExportSpacing,
    digests: &BTreeMap<String, String>,
) -> Result<()> {
    if let Some(figs) = figs {
        write_index(
            &dir.join("index.html"),
            "stride solve",
            &[(std::path::PathBuf::new(), figs)],
        )?;
    }
    let manifest =
        Manifest::of_folder_with(dir, id.clone(), PROGRAM.to_string(), spacing, digests)?;
    write_json(&dir.join(MANIFEST), &manifest)?;
    Ok(())
}

/// The end speeds for people: one value for a periodic step, both ends otherwise.
fn end_speeds(s: &Summary) -> String {
    let (start, end) = (
        s.sdot_start.unwrap_or(f64::NAN),
        s.sdot_end.unwrap_or(f64::NAN),
    );
    match s.boundary {
        Boundary::Periodic => format!("sdot(0) = sdot(1) = {start:.4}"),
        _ => format!("sdot(0) = {start:.4}, sdot(1) = {end:.4}"),
    }
}

/// The report of a solved step, on standard output (logs go to standard error).
fn console(s: &Summary, checked: &Checked) {
    match (&s.infeasible, s.step_time_s, s.speed_kmh) {
        (Some(inf), _, _) => println!("{}", inf.message),
        (None, None, _) if s.unbounded.is_some() => {
            if let Some(u) = &s.unbounded {
                println!("{}", u.message);
            }
        }
        (None, Some(t), Some(v)) => {
            println!(
                "step time {t:.4} s, speed {v:.3} km/h, {} (sdot_i_max {:.4}, sdot_f_max {:.4})",
                end_speeds(s),
                s.sdot_i_max.unwrap_or(f64::NAN),
                s.sdot_f_max.unwrap_or(f64::NAN),
            );
            if let Some(r) = s.reachability_step_time_s {
                println!(
                    "reachability solver: {r:.4} s ({:+.3} %)",
                    100.0 * (r - t) / t
                );
            }
            if let Some(m) = &s.max_violation {
                println!(
                    "exact check: equations of motion {:.1e}, inequalities {:.1e} (relative)",
                    m.equations_of_motion, m.inequalities
                );
            }
            if let Some((v, sim)) = checked {
                print!("{}{}", report(v, sim), verdict(v, None));
            }
        }
        _ => {}
    }
}

fn nfb_csv(sol: &Solution) -> Csv {
    let mut csv = Csv::new(&["s", "sdot_max", "sdot_min", "b_max", "b_min", "a_star", "f"]);
    for n in &sol.phase_plane.nfb {
        csv.row(&[
            n.s,
            n.b_max.max(0.0).sqrt(),
            n.b_min.max(0.0).sqrt(),
            n.b_max,
            n.b_min,
            n.a_star,
            n.f,
        ]);
    }
    csv
}

/// `profile.csv` columns (README.md "Inputs"): `t,s,sdot,sddot`, the six torques, contact forces,
/// `zmp_x`, then the phase, `q`, `qd`, `qdd`, the saturated constraints and the smooth
/// piece (`verify::pieces_of`: one more at each instant the export repeats), one row per
/// sample of the exported trajectory (`stride_biped::dense_trajectory`).
fn profile_csv(export: &Trajectory) -> Csv {
    // The columns `stride verify` reads by name come from its own constants.
    let mut header: Vec<String> = ["t", "s", "sdot", "sddot"]
        .into_iter()
        .chain(verify::TORQUE_COLUMNS)
        .chain(verify::FORCE_COLUMNS)
        .chain(["zmp_x", "phase"])
        .map(str::to_string)
        .collect();
    for prefix in ["", "d_", "dd_"] {
        header.extend(verify::COORD_COLUMNS.iter().map(|c| format!("{prefix}{c}")));
    }
    header.push("saturated".to_string());
    header.push(verify::PIECE_COLUMN.to_string());
    let mut csv = Csv::new(&header);
    let rows: Vec<_> = export
        .samples
        .iter()
        .zip(verify::pieces_of(export))
        .collect();
    csv.rows_with(&rows, |row, &(p, piece)| {
        let f = &p.forces;
        let names = lambda_names(p.phase);
        for v in [p.t, p.s, p.sdot, p.sddot].iter().chain(p.tau.iter()) {
            row.num(*v);
        }
        for v in [
            f.stance_heel_z,
            f.stance_toe_z,
            f.stance_x,
            f.swing_heel_z,
            f.swing_x,
        ] {
            row.num(v);
        }
        row.opt(p.zmp_x).text(&p.phase.to_string());
        for v in [&p.q, &p.qd, &p.qdd] {
            for x in v.iter() {
                row.num(*x);
            }
        }
        let saturated: Vec<&str> = p.saturated.iter().map(|&j| names[j]).collect();
        row.text(&saturated.join(";")).text(&piece.to_string());
    });
    csv
}
