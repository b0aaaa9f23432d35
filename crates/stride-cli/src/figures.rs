//! The paper's figures (Figs. 9-19) drawn from a solved step or a sweep. Each function
//! writes `<dir>/<name>.svg` and `.png` and returns the stem written.

use std::path::{Path, PathBuf};

use anyhow::Result;
use stride_biped::{Step, Trajectory};
use stride_dynamics::kinematics;
use stride_gait::projection::lambda_names;
use stride_gait::Phase;

use crate::plot::{render, Chart, Series, Style};

/// A figure written to disk: its file stem and caption.
#[derive(Debug, Clone)]
pub struct Figure {
    /// Path without extension (`.svg` and `.png` exist beside it).
    pub stem: PathBuf,
    /// One-line caption for the index page.
    pub caption: String,
}

fn write(dir: &Path, name: &str, caption: &str, chart: &Chart) -> Result<Figure> {
    let stem = dir.join(name);
    render(chart, &stem)?;
    Ok(Figure {
        stem,
        caption: caption.to_string(),
    })
}

fn series_t(traj: &Trajectory, f: impl Fn(&stride_biped::Sample) -> f64) -> Vec<(f64, f64)> {
    traj.samples.iter().map(|p| (p.t, f(p))).collect()
}

fn limit_lines(t_end: f64, limit: f64, color: usize) -> [Series; 2] {
    [
        Series::new(
            "limit",
            vec![(0.0, limit), (t_end, limit)],
            Style::Dashed,
            color,
        ),
        Series::new(
            "",
            vec![(0.0, -limit), (t_end, -limit)],
            Style::Dashed,
            color,
        ),
    ]
}

/// One kind of joint for Figs. 11-13: its name, the torque indices of its stance and swing
/// joints, its limit and the figure's number.
struct JointFigure {
    joint: &'static str,
    stance: usize,
    swing: usize,
    limit: f64,
    fig: u32,
}

/// Figs. 11-13: stance and swing torques of one joint kind against the limit.
fn torque_figure(dir: &Path, traj: &Trajectory, step: &Step, j: &JointFigure) -> Result<Figure> {
    let (joint, limit) = (j.joint, j.limit);
    let t_end = traj.samples.last().map_or(1.0, |p| p.t);
    let mut chart = Chart::new(
        &format!("Fig. {}: {joint} torques", j.fig),
        "time t (s)",
        &format!("{joint} torque (N m)"),
    )
    .with(Series::new(
        &format!("stance {joint}"),
        series_t(traj, |p| p.tau[j.stance]),
        Style::Bold,
        0,
    ))
    .with(Series::new(
        &format!("swing {joint}"),
        series_t(traj, |p| p.tau[j.swing]),
        Style::Line,
        1,
    ));
    for l in limit_lines(t_end, limit, 6) {
        chart = chart.with(l);
    }
    chart = chart.with(heel_strike_marker(traj, step, -limit, limit));
    write(
        dir,
        &format!("fig{}_{joint}_torques", j.fig),
        &format!(
            "Fig. {}: stance and swing {joint} torques against ±{limit} N m",
            j.fig
        ),
        &chart,
    )
}

/// A dashed vertical line at the time of heel strike (`s = s_c`).
fn heel_strike_marker(traj: &Trajectory, step: &Step, y0: f64, y1: f64) -> Series {
    let s_c = step.pattern().s_c();
    let t = traj
        .samples
        .iter()
        .find(|p| p.s >= s_c)
        .map_or(0.0, |p| p.t);
    Series::new("heel strike", vec![(t, y0), (t, y1)], Style::Dashed, 7)
}

/// Figs. 11-18 from the trajectory of a solved step.
pub fn trajectory_figures(dir: &Path, step: &Step, traj: &Trajectory) -> Result<Vec<Figure>> {
    let lim = step.robot().torque_limits;
    let joint = |joint, stance, swing, limit, fig| JointFigure {
        joint,
        stance,
        swing,
        limit,
        fig,
    };
    let joints = [
        joint("ankle", 0, 5, lim.ankle, 11),
        joint("knee", 1, 4, lim.knee, 12),
        joint("hip", 2, 3, lim.hip, 13),
    ];
    let mut out = joints
        .iter()
        .map(|j| torque_figure(dir, traj, step, j))
        .collect::<Result<Vec<_>>>()?;
    out.push(normal_force_figure(dir, step, traj)?);
    out.push(non_slip_figure(dir, step, traj)?);
    out.push(zmp_figure(dir, step, traj)?);
    out.push(saturation_figure(dir, traj)?);
    out.push(stick_figure(dir, step, traj)?);
    Ok(out)
}

/// Fig. 14: the normal forces at heel and toe, their total and the weight.
fn normal_force_figure(dir: &Path, step: &Step, traj: &Trajectory) -> Result<Figure> {
    let weight = step.robot().total_mass() * step.robot().gravity;
    let forces = Chart::new(
        "Fig. 14: normal ground reaction forces",
        "time t (s)",
        "normal force (N)",
    )
    .with(Series::new(
        "stance heel",
        series_t(traj, |p| p.forces.stance_heel_z),
        Style::Line,
        0,
    ))
    .with(Series::new(
        "stance toe",
        series_t(traj, |p| p.forces.stance_toe_z),
        Style::Line,
        1,
    ))
    .with(Series::new(
        "swing heel",
        series_t(traj, |p| p.forces.swing_heel_z),
        Style::Line,
        2,
    ))
    .with(Series::new(
        "total",
        series_t(traj, |p| p.forces.normal()),
        Style::Bold,
        3,
    ))
    .with(Series::new(
        "weight m g",
        series_t(traj, |_| weight),
        Style::Dashed,
        6,
    ))
    .with(heel_strike_marker(traj, step, 0.0, weight));
    write(
        dir,
        "fig14_normal_forces",
        "Fig. 14: normal forces at heel and toe (must stay >= 0)",
        &forces,
    )
}

/// Fig. 15: the friction margins `mu N - |F_x|` of the stance foot and the front heel.
fn non_slip_figure(dir: &Path, step: &Step, traj: &Trajectory) -> Result<Figure> {
    let mu = step.pattern().mu();
    let stance_margin = |p: &stride_biped::Sample| match p.phase {
        Phase::Ssp => {
            mu * (p.forces.stance_heel_z + p.forces.stance_toe_z) - p.forces.stance_x.abs()
        }
        Phase::Dsp => mu * p.forces.stance_toe_z - p.forces.stance_x.abs(),
    };
    let swing_margin = |p: &stride_biped::Sample| match p.phase {
        Phase::Ssp => f64::NAN,
        Phase::Dsp => mu * p.forces.swing_heel_z - p.forces.swing_x.abs(),
    };
    let slip = Chart::new(
        "Fig. 15: non-slip margins mu N - |F_x|",
        "time t (s)",
        "margin (N)",
    )
    .with(Series::new(
        "stance foot",
        series_t(traj, stance_margin),
        Style::Bold,
        0,
    ))
    .with(Series::new(
        "front heel (DSP)",
        series_t(traj, swing_margin),
        Style::Line,
        1,
    ))
    .with(Series::new(
        "zero",
        series_t(traj, |_| 0.0),
        Style::Dashed,
        6,
    ));
    write(
        dir,
        "fig15_non_slip",
        "Fig. 15: friction margins (must stay >= 0)",
        &slip,
    )
}

/// An edge of the support polygon.
#[derive(Clone, Copy)]
enum SupportEdge {
    Rear,
    Front,
}

/// Fig. 16: the ZMP between the rear and the front edge of the support polygon.
fn zmp_figure(dir: &Path, step: &Step, traj: &Trajectory) -> Result<Figure> {
    let robot = step.robot();
    let support = |p: &stride_biped::Sample, edge: SupportEdge| {
        let pts = kinematics::points(robot, &p.q);
        match (p.phase, edge) {
            (Phase::Ssp, SupportEdge::Rear) => pts.stance_heel.x,
            (Phase::Ssp, SupportEdge::Front) => pts.stance_toe.x,
            (Phase::Dsp, SupportEdge::Rear) => pts.stance_toe.x,
            (Phase::Dsp, SupportEdge::Front) => pts.swing_heel.x,
        }
    };
    let zmp = Chart::new("Fig. 16: ZMP and the support region", "time t (s)", "x (m)")
        .with(Series::new(
            "ZMP",
            series_t(traj, |p| p.zmp_x.unwrap_or(f64::NAN)),
            Style::Bold,
            0,
        ))
        .with(Series::new(
            "rear edge of support",
            series_t(traj, |p| support(p, SupportEdge::Rear)),
            Style::Dashed,
            1,
        ))
        .with(Series::new(
            "front edge of support",
            series_t(traj, |p| support(p, SupportEdge::Front)),
            Style::Dashed,
            2,
        ));
    write(
        dir,
        "fig16_zmp",
        "Fig. 16: ZMP within the support polygon",
        &zmp,
    )
}

/// Fig. 17: intervals of time in which each constraint is saturated, one labelled row per
/// constraint that saturates somewhere.
fn saturation_figure(dir: &Path, traj: &Trajectory) -> Result<Figure> {
    let mut chart = Chart::new(
        "Fig. 17: intervals of constraint saturation",
        "time t (s)",
        "saturated constraint (row)",
    );
    let mut row = 0usize;
    for phase in [Phase::Ssp, Phase::Dsp] {
        let names = lambda_names(phase);
        for (j, name) in names.iter().enumerate() {
            let on = |p: &stride_biped::Sample| p.phase == phase && p.saturated.contains(&j);
            if !traj.samples.iter().any(on) {
                continue;
            }
            let y = row as f64;
            let pts: Vec<(f64, f64)> = traj
                .samples
                .iter()
                .map(|p| (p.t, if on(p) { y } else { f64::NAN }))
                .collect();
            chart = chart.with(Series::new("", pts, Style::Bold, row));
            chart
                .annotations
                .push((0.0, y + 0.45, format!("{phase}: {name}"), row));
            row += 1;
        }
    }
    let t_end = traj.samples.last().map_or(1.0, |p| p.t);
    chart.x_range = Some((-0.01 * t_end, 1.02 * t_end));
    chart.y_range = Some((-0.5, row as f64 + 0.2));
    write(
        dir,
        "fig17_saturation",
        "Fig. 17: which constraint is saturated when",
        &chart,
    )
}

/// Fig. 18: stick diagram of the step at equal time intervals.
fn stick_figure(dir: &Path, step: &Step, traj: &Trajectory) -> Result<Figure> {
    let robot = step.robot();
    let mut chart = Chart::new("Fig. 18: stick diagram of the step", "x (m)", "z (m)");
    chart.equal_aspect = true;
    let t_end = traj.samples.last().map_or(0.0, |p| p.t);
    let frames = 12;
    for k in 0..=frames {
        let target = t_end * k as f64 / frames as f64;
        let Some(p) = traj
            .samples
            .iter()
            .min_by(|a, b| (a.t - target).abs().total_cmp(&(b.t - target).abs()))
        else {
            continue;
        };
        let pts = kinematics::points(robot, &p.q);
        let trunk_top =
            pts.hip + nalgebra::Vector2::new(p.q[3].sin(), p.q[3].cos()) * robot.links.trunk.length;
        let chain = [
            pts.stance_toe,
            pts.stance_heel,
            pts.stance_ankle,
            pts.stance_toe,
            pts.stance_ankle,
            pts.stance_knee,
            pts.hip,
            trunk_top,
            pts.hip,
            pts.swing_knee,
            pts.swing_ankle,
            pts.swing_heel,
            pts.swing_toe,
            pts.swing_ankle,
        ];
        let label = if k == 0 { "posture" } else { "" };
        chart = chart.with(Series::new(
            label,
            chain.iter().map(|v| (v.x, v.y)).collect(),
            Style::Line,
            if p.phase == Phase::Ssp { 0 } else { 1 },
        ));
    }
    chart = chart.with(Series::new(
        "ground",
        vec![(-0.6, 0.0), (0.8, 0.0)],
        Style::Dashed,
        6,
    ));
    write(
        dir,
        "fig18_stick_diagram",
        "Fig. 18: stick diagram (blue: SSP, red: DSP)",
        &chart,
    )
}

/// Fig. 19: walking speed against step length from a sweep (`None` speeds are infeasible).
pub fn speed_figure(
    dir: &Path,
    points: &[(f64, Option<f64>)],
    best: Option<(f64, f64)>,
) -> Result<Figure> {
    let ok: Vec<(f64, f64)> = points
        .iter()
        .filter_map(|&(d, v)| v.map(|v| (d, v)))
        .collect();
    let mut chart = Chart::new(
        "Fig. 19: walking speed vs step length",
        "step length D_s (m)",
        "speed (km/h)",
    )
    .with(Series::new(
        "fastest periodic step",
        ok.clone(),
        Style::Line,
        0,
    ))
    .with(Series::new("", ok, Style::Points, 0));
    let bad: Vec<(f64, f64)> = points
        .iter()
        .filter(|p| p.1.is_none())
        .map(|p| (p.0, 0.0))
        .collect();
    if !bad.is_empty() {
        chart = chart.with(Series::new(
            "infeasible (plotted at 0)",
            bad,
            Style::Points,
            1,
        ));
    }
    if let Some((d, v)) = best {
        chart = chart.with(Series::new(
            "best (refined)",
            vec![(d, v)],
            Style::Points,
            2,
        ));
    }
    write(
        dir,
        "speed_vs_step_length",
        "Fig. 19: speed against step length",
        &chart,
    )
}

/// Fig. 9: the phase plane — NFB, lower boundary, critical points, branches, switching
/// curve and the solution, in `(s, sdot)`.
pub fn phase_plane_figure(dir: &Path, sol: &stride_biped::Solution) -> Result<Figure> {
    let pp = &sol.phase_plane;
    let mut chart = Chart::new("Fig. 9: phase plane", "path parameter s", "sdot (1/s)")
        .with(Series::new(
            "NFB sdot_max(s)",
            pp.nfb
                .iter()
                .map(|n| (n.s, n.b_max.max(0.0).sqrt()))
                .collect(),
            Style::Line,
            6,
        ))
        .with(Series::new(
            "lower boundary sdot_min(s)",
            pp.nfb
                .iter()
                .map(|n| (n.s, n.b_min.max(0.0).sqrt()))
                .collect(),
            Style::Dashed,
            6,
        ));
    for series in branch_series(pp) {
        chart = chart.with(series);
    }
    chart = chart.with(Series::new(
        "minimum-time solution",
        sol.trajectory
            .samples
            .iter()
            .map(|p| (p.s, p.sdot))
            .collect(),
        Style::Bold,
        0,
    ));
    chart = chart.with(Series::new(
        "critical points",
        pp.critical_points.iter().map(|c| (c.s, c.sdot)).collect(),
        Style::Points,
        1,
    ));
    chart = chart.with(Series::new(
        "switch points",
        sol.summary
            .switch_points
            .iter()
            .map(|c| (c.s, c.sdot))
            .collect(),
        Style::Points,
        2,
    ));
    let top = sol
        .trajectory
        .samples
        .iter()
        .map(|p| p.sdot)
        .fold(0.0_f64, f64::max);
    chart.x_range = Some((0.0, 1.0));
    chart.y_range = Some((0.0, (2.0 * top).max(1.0)));
    write(
        dir,
        "fig09_phase_plane",
        "Fig. 9: NFB, critical points, branches and the solution",
        &chart,
    )
}

/// The branches of the switching curve and the start and end branches, one legend entry
/// for each role.
fn branch_series(pp: &stride_phase::PhasePlane) -> Vec<Series> {
    let mut labelled = [false; 3];
    let mut out = Vec::with_capacity(pp.branches.len());
    for br in &pp.branches {
        let (label, color, idx) = match br.role {
            stride_phase::BranchRole::Switching => ("switching-curve branches", 3, 0),
            stride_phase::BranchRole::Start => ("start branch", 2, 1),
            stride_phase::BranchRole::End => ("end branch", 4, 2),
        };
        let l = if labelled[idx] { "" } else { label };
        labelled[idx] = true;
        out.push(Series::new(
            l,
            br.nodes
                .iter()
                .map(|n| (n.s, n.b.max(0.0).sqrt()))
                .collect(),
            Style::Dashed,
            color,
        ));
    }
    out
}

/// Fig. 10: the sink/source function along the NFB in the paper's form,
/// `sddot/sdot - d sdot_max/ds = f / (2 sdot_max)` with `f = 2 a* - b_max'` (same sign as
/// `f`: positive at a sink, negative at a source).
pub fn sink_source_figure(dir: &Path, sol: &stride_biped::Solution) -> Result<Figure> {
    let pp = &sol.phase_plane;
    let f: Vec<(f64, f64)> = pp
        .nfb
        .iter()
        .map(|n| (n.s, n.f / (2.0 * n.b_max.max(f64::MIN_POSITIVE).sqrt())))
        .collect();
    let mut vals: Vec<f64> = f
        .iter()
        .map(|p| p.1.abs())
        .filter(|v| v.is_finite())
        .collect();
    vals.sort_by(f64::total_cmp);
    let clip = vals
        .get(vals.len() * 9 / 10)
        .copied()
        .unwrap_or(1.0)
        .max(1.0)
        * 1.5;
    let mut chart = Chart::new(
        "Fig. 10: sink (f > 0) and source (f < 0) along the NFB",
        "path parameter s",
        "sddot/sdot - d sdot_max/ds (1/s)",
    )
    .with(Series::new("on the NFB", f, Style::Line, 0))
    .with(Series::new(
        "0",
        vec![(0.0, 0.0), (1.0, 0.0)],
        Style::Dashed,
        6,
    ))
    .with(Series::new(
        "critical points",
        pp.critical_points.iter().map(|c| (c.s, 0.0)).collect(),
        Style::Points,
        1,
    ));
    chart.x_range = Some((0.0, 1.0));
    chart.y_range = Some((-clip, clip));
    write(
        dir,
        "fig10_sink_source",
        "Fig. 10: sink/source function of the NFB",
        &chart,
    )
}

/// Every figure of a solved step (Figs. 9-18); Figs. 11-18 only when it is feasible.
pub fn step_figures(dir: &Path, step: &Step, sol: &stride_biped::Solution) -> Result<Vec<Figure>> {
    let mut out = vec![phase_plane_figure(dir, sol)?, sink_source_figure(dir, sol)?];
    if !sol.trajectory.samples.is_empty() {
        out.extend(trajectory_figures(dir, step, &sol.trajectory)?);
    }
    Ok(out)
}
