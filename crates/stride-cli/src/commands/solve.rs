//! `stride solve`: one step solved, exported, checked and written.

use std::path::Path;

use anyhow::{Context, Result};
use stride_gait::projection::lambda_names;
use stride_sweep::verify;
use stride_sweep::{Solution, Trajectory};

use super::index::write_index;
use super::verify::{check, report};
use crate::figures;
use crate::output::{write_json, Csv};
use crate::{Inputs, SolverArgs};

/// `stride solve`.
pub fn solve(
    inputs: &Inputs,
    out: &Path,
    draw: bool,
    cross_check: bool,
    args: &SolverArgs,
) -> Result<()> {
    let step = inputs.step_with(args.method())?;
    let options = args.options(cross_check)?;
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let started = std::time::Instant::now();
    let sol = stride_sweep::solve_step(&step, &options)?;
    let elapsed = started.elapsed();
    write_json(&out.join("inputs.json"), &verify::inputs_of(&step))?;
    nfb_csv(&sol).write(&out.join("nfb.csv"))?;
    let export = &sol.export;
    let profile_path = out.join("profile.csv");
    profile_csv(export).write(&profile_path)?;
    let mut summary = sol.summary.clone();
    let checked = if export.samples.is_empty() {
        None
    } else {
        Some(check(step.robot(), step.gait(), &profile_path)?)
    };
    if let Some((v, sim)) = &checked {
        summary.verification = Some(v.clone());
        summary.forward_simulation = Some(sim.clone());
    }
    write_json(&out.join("summary.json"), &summary)?;
    if draw {
        let figs = figures::step_figures(out, &step, &sol)?;
        write_index(&out.join("index.html"), "stride solve", &figs)?;
    }
    let s = &summary;
    match (&s.infeasible, s.step_time_s, s.speed_kmh) {
        (Some(inf), _, _) => eprintln!("{}", inf.message),
        (None, Some(t), Some(v)) => {
            eprintln!(
                "step time {t:.4} s, speed {v:.3} km/h, sdot(0) = sdot(1) = {:.4} (sdot_i_max {:.4}, sdot_f_max {:.4})",
                s.sdot_start.unwrap_or(f64::NAN),
                s.sdot_i_max.unwrap_or(f64::NAN),
                s.sdot_f_max.unwrap_or(f64::NAN),
            );
            if let Some(r) = s.reachability_step_time_s {
                eprintln!(
                    "reachability solver: {r:.4} s ({:+.3} %)",
                    100.0 * (r - t) / t
                );
            }
            if let Some(m) = &s.max_violation {
                eprintln!(
                    "exact check: equations of motion {:.1e}, inequalities {:.1e} (relative)",
                    m.equations_of_motion, m.inequalities
                );
            }
            if let Some((v, sim)) = &checked {
                eprint!("{}", report(v, sim));
            }
        }
        _ => {}
    }
    eprintln!(
        "solved in {:.1} ms; wrote {}",
        elapsed.as_secs_f64() * 1e3,
        out.display()
    );
    Ok(())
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

/// `profile.csv` columns (SPEC 9): `t,s,sdot,sddot`, the six torques, contact forces,
/// `zmp_x`, then the phase, `q`, `qd`, `qdd` and the saturated constraints, one row per
/// sample of the exported trajectory (`stride_sweep::dense_trajectory`).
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
    let mut csv = Csv::new(&header);
    for p in &export.samples {
        let f = &p.forces;
        let mut cells: Vec<String> = [p.t, p.s, p.sdot, p.sddot]
            .iter()
            .chain(p.tau.iter())
            .chain(
                [
                    f.stance_heel_z,
                    f.stance_toe_z,
                    f.stance_x,
                    f.swing_heel_z,
                    f.swing_x,
                ]
                .iter(),
            )
            .map(|v| v.to_string())
            .collect();
        cells.push(p.zmp_x.map_or_else(String::new, |z| z.to_string()));
        cells.push(p.phase.to_string());
        for v in [&p.q, &p.qd, &p.qdd] {
            cells.extend(v.iter().map(|x| x.to_string()));
        }
        let names = lambda_names(p.phase);
        cells.push(
            p.saturated
                .iter()
                .map(|&j| names[j])
                .collect::<Vec<_>>()
                .join(";"),
        );
        csv.row_text(&cells);
    }
    csv
}
