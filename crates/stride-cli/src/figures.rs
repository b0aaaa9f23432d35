//! The paper's figures (Figs. 9-19) drawn from a solved step or a sweep. Each [`Chart`] is
//! built from the results alone, then written as `<dir>/<name>.svg` and `.png` with its
//! caption ([`CAPTIONS`]).

use std::path::{Path, PathBuf};

use anyhow::Result;
use stride_biped::{Step, Trajectory};
use stride_dynamics::{kinematics, Num};
use stride_gait::projection::lambda_names;
use stride_gait::Phase;
use stride_sweep::{Best, SweepPoint};

use crate::plot::palette::{BLACK, BLUE, BROWN, CYAN, GREEN, GREY, ORANGE, PINK, PURPLE, RED};
use crate::plot::{render, Chart, Series, Style};

/// The figures the tool draws: file stem (without `.svg` / `.png`) and caption, "Fig. N —
/// what it shows".
pub const CAPTIONS: [(&str, &str); 11] = [
    (
        "fig09_phase_plane",
        "Fig. 9 — The phase plane (s, sdot) of the step: no motion is admissible above the \
         NFB (the highest admissible speed sdot_max at each s) or below the lower boundary. \
         The minimum-time solution (bold) follows maximum and minimum acceleration and \
         changes between them at the switch points; it runs along the switching-curve \
         branches (started at the critical points of the NFB) and the start and end branches \
         (from the prescribed speeds at s = 0 and s = 1).",
    ),
    (
        "fig10_sink_source",
        "Fig. 10 — The sink/source function along the NFB: positive where trajectories run \
         into the NFB (a sink), negative where they leave it (a source). Its zeros are the \
         critical points, where a switching-curve branch starts.",
    ),
    (
        "fig11_ankle_torques",
        "Fig. 11 — Ankle torques of the stance leg (bold) and the swing leg over the step, \
         against their limits (dashed grey). Heel strike (dashed vertical line) ends the \
         single support (SSP, one foot on the ground) and starts the double support (DSP).",
    ),
    (
        "fig12_knee_torques",
        "Fig. 12 — Knee torques of the stance leg (bold) and the swing leg over the step, \
         against their limits (dashed grey). Heel strike (dashed vertical line) ends the \
         single support (SSP) and starts the double support (DSP).",
    ),
    (
        "fig13_hip_torques",
        "Fig. 13 — Hip torques of the stance leg (bold) and the swing leg over the step, \
         against their limits (dashed grey). Heel strike (dashed vertical line) ends the \
         single support (SSP) and starts the double support (DSP).",
    ),
    (
        "fig14_normal_forces",
        "Fig. 14 — Normal ground reaction forces at the stance heel, the stance toe and the \
         front heel, their total (wide pale line) and the weight m g. Each must stay at or \
         above 0. The front (swing) heel carries load only in double support, after heel \
         strike.",
    ),
    (
        "fig15_non_slip",
        "Fig. 15 — Friction margins mu N - |F_x| of the stance foot and, in double support, \
         of the front heel: a foot would slip where its margin fell below 0.",
    ),
    (
        "fig16_zmp",
        "Fig. 16 — The zero-moment point (ZMP) between the rear and the front edge of the \
         support region: heel to toe of the stance foot in single support, stance toe to \
         front heel in double support.",
    ),
    (
        "fig17_saturation",
        "Fig. 17 — When each constraint is saturated (at its limit): one row per constraint \
         that saturates somewhere in the step, blue in single support (SSP), red in double \
         support (DSP).",
    ),
    (
        "fig18_stick_diagram",
        "Fig. 18 — Stick diagram of the step: the posture at equal time intervals, blue in \
         single support (SSP, the stance foot alone on the ground), red in double support \
         (DSP, after heel strike, both feet on the ground).",
    ),
    (
        "speed_vs_step_length",
        "Fig. 19 — Walking speed of the fastest periodic step against the step length, one \
         line per (s_c, mu) of the sweep through its certified points. Step lengths without a \
         certified step are crosses under the axis, a row per line; the refined fastest step \
         of each line is a triangle, the fastest of the sweep is ringed.",
    ),
];

/// The caption of the tool's figure with file stem `stem`, if it is one.
pub fn caption(stem: &str) -> Option<&'static str> {
    CAPTIONS.iter().find(|(s, _)| *s == stem).map(|(_, c)| *c)
}

/// A figure written to disk: its file stem and caption.
#[derive(Debug, Clone)]
pub struct Figure {
    /// Path without extension (`.svg` and `.png` exist beside it).
    pub stem: PathBuf,
    /// Caption for the index page ("Fig. N — what it shows").
    pub caption: String,
}

fn write(dir: &Path, name: &str, chart: &Chart) -> Result<Figure> {
    write_captioned(dir, name, caption(name).unwrap_or(name), chart)
}

/// Write `chart` as `<dir>/<name>.svg` and `.png`, captioned `caption` ("Fig. N — what it
/// shows").
pub(crate) fn write_captioned(
    dir: &Path,
    name: &str,
    caption: &str,
    chart: &Chart,
) -> Result<Figure> {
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

/// The dashed grey lines at `±limit` N m from `t = 0` to `t_end`, one legend entry.
pub(crate) fn limit_lines(t_end: f64, limit: f64) -> [Series; 2] {
    let label = format!("limit ±{} N m", Num(limit));
    [
        Series::new(
            &label,
            vec![(0.0, limit), (t_end, limit)],
            Style::Dashed,
            GREY,
        ),
        Series::new(
            &label,
            vec![(0.0, -limit), (t_end, -limit)],
            Style::Dashed,
            GREY,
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
fn torque_chart(traj: &Trajectory, step: &Step, j: &JointFigure) -> Chart {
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
        BLUE,
    ))
    .with(Series::new(
        &format!("swing {joint}"),
        series_t(traj, |p| p.tau[j.swing]),
        Style::Line,
        RED,
    ));
    for l in limit_lines(t_end, limit) {
        chart = chart.with(l);
    }
    chart = chart.with(heel_strike_marker(traj, step, -limit, limit));
    chart
}

/// The time of heel strike (`s = s_c`), where double support begins.
fn heel_strike_time(traj: &Trajectory, step: &Step) -> f64 {
    let s_c = step.pattern().s_c();
    traj.samples
        .iter()
        .find(|p| p.s >= s_c)
        .map_or(0.0, |p| p.t)
}

/// A dashed vertical line at the time of heel strike (`s = s_c`).
fn heel_strike_marker(traj: &Trajectory, step: &Step, y0: f64, y1: f64) -> Series {
    let t = heel_strike_time(traj, step);
    Series::new(
        "heel strike (DSP begins)",
        vec![(t, y0), (t, y1)],
        Style::Dashed,
        CYAN,
    )
}

/// Figs. 11-18 from the trajectory of a solved step: file stem and chart.
fn trajectory_charts(step: &Step, traj: &Trajectory) -> Vec<(String, Chart)> {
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
    let mut out: Vec<(String, Chart)> = joints
        .iter()
        .map(|j| {
            let name = format!("fig{}_{}_torques", j.fig, j.joint);
            (name, torque_chart(traj, step, j))
        })
        .collect();
    let named = |name: &str, chart| (name.to_string(), chart);
    out.extend([
        named("fig14_normal_forces", normal_force_chart(step, traj)),
        named("fig15_non_slip", non_slip_chart(step, traj)),
        named("fig16_zmp", zmp_chart(step, traj)),
        named("fig17_saturation", saturation_chart(step, traj)),
        named("fig18_stick_diagram", stick_chart(step, traj)),
    ]);
    out
}

/// Fig. 14: the normal forces at heel and toe, their total (a pale band beneath, so the
/// force it equals stays visible) and the weight.
fn normal_force_chart(step: &Step, traj: &Trajectory) -> Chart {
    let weight = step.robot().total_mass() * step.robot().gravity;
    let top = traj
        .samples
        .iter()
        .map(|p| p.forces.normal())
        .fold(weight, f64::max);
    Chart::new(
        "Fig. 14: normal ground reaction forces",
        "time t (s)",
        "normal force (N)",
    )
    .with(Series::new(
        "total",
        series_t(traj, |p| p.forces.normal()),
        Style::Band,
        ORANGE,
    ))
    .with(Series::new(
        "weight m g",
        series_t(traj, |_| weight),
        Style::Dashed,
        GREY,
    ))
    .with(Series::new(
        "stance heel",
        series_t(traj, |p| p.forces.stance_heel_z),
        Style::Line,
        BLUE,
    ))
    .with(Series::new(
        "stance toe",
        series_t(traj, |p| p.forces.stance_toe_z),
        Style::Line,
        RED,
    ))
    .with(Series::new(
        "front (swing) heel",
        series_t(traj, |p| p.forces.swing_heel_z),
        Style::Line,
        GREEN,
    ))
    .with(heel_strike_marker(traj, step, 0.0, top))
}

/// Fig. 15: the friction margins `mu N - |F_x|` of the stance foot and the front heel.
fn non_slip_chart(step: &Step, traj: &Trajectory) -> Chart {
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
    let top = traj
        .samples
        .iter()
        .map(stance_margin)
        .chain(traj.samples.iter().map(swing_margin))
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max);
    Chart::new(
        "Fig. 15: non-slip margins mu N - |F_x|",
        "time t (s)",
        "margin (N)",
    )
    .with(Series::new(
        "0: slipping below",
        series_t(traj, |_| 0.0),
        Style::Dashed,
        GREY,
    ))
    .with(Series::new(
        "stance foot",
        series_t(traj, stance_margin),
        Style::Bold,
        BLUE,
    ))
    .with(Series::new(
        "front heel (DSP)",
        series_t(traj, swing_margin),
        Style::Line,
        RED,
    ))
    .with(heel_strike_marker(traj, step, 0.0, top))
}

/// An edge of the support polygon.
#[derive(Clone, Copy)]
enum SupportEdge {
    Rear,
    Front,
}

/// Fig. 16: the ZMP between the rear and the front edge of the support polygon.
fn zmp_chart(step: &Step, traj: &Trajectory) -> Chart {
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
    let rear = series_t(traj, |p| support(p, SupportEdge::Rear));
    let front = series_t(traj, |p| support(p, SupportEdge::Front));
    let lo = rear.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
    let hi = front.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
    Chart::new("Fig. 16: ZMP and the support region", "time t (s)", "x (m)")
        .with(Series::new(
            "rear edge of support",
            rear,
            Style::Dashed,
            RED,
        ))
        .with(Series::new(
            "front edge of support",
            front,
            Style::Dashed,
            GREEN,
        ))
        .with(Series::new(
            "ZMP",
            series_t(traj, |p| p.zmp_x.unwrap_or(f64::NAN)),
            Style::Bold,
            BLUE,
        ))
        .with(heel_strike_marker(traj, step, lo, hi))
}

/// The constraints of `phase` saturated somewhere in the step: index and name.
fn saturated_rows(traj: &Trajectory, phase: Phase) -> Vec<(usize, &'static str)> {
    lambda_names(phase)
        .into_iter()
        .enumerate()
        .filter(|(j, _)| {
            traj.samples
                .iter()
                .any(|p| p.phase == phase && p.saturated.contains(j))
        })
        .collect()
}

/// Polyline points at height `y` over the time each sample where `on` holds stands for
/// (from the midpoint with the sample before to the midpoint with the one after, at least
/// 0.4 % of the step wide, about 3 pixels), broken by NaN elsewhere: a constraint
/// saturated for an instant still shows.
fn bars(traj: &Trajectory, y: f64, on: impl Fn(&stride_biped::Sample) -> bool) -> Vec<(f64, f64)> {
    let s = &traj.samples;
    let half = 0.002 * s.last().map_or(0.0, |p| p.t);
    let mut spans: Vec<(f64, f64)> = Vec::new();
    for (i, p) in s.iter().enumerate().filter(|(_, p)| on(p)) {
        let before = s.get(i.wrapping_sub(1)).map_or(p.t, |q| 0.5 * (q.t + p.t));
        let after = s.get(i + 1).map_or(p.t, |q| 0.5 * (q.t + p.t));
        let span = (before.min(p.t - half), after.max(p.t + half));
        match spans.last_mut() {
            Some(last) if span.0 <= last.1 => last.1 = last.1.max(span.1),
            _ => spans.push(span),
        }
    }
    spans
        .into_iter()
        .flat_map(|(a, b)| [(a, y), (b, y), (b, f64::NAN)])
        .collect()
}

/// Fig. 17: intervals of time in which each constraint is saturated, one row per
/// constraint that saturates somewhere, named on the axis, the first at the top.
fn saturation_chart(step: &Step, traj: &Trajectory) -> Chart {
    let mut chart = Chart::new(
        "Fig. 17: intervals of constraint saturation",
        "time t (s)",
        "",
    );
    let rows: Vec<(Phase, usize, &str)> = [Phase::Ssp, Phase::Dsp]
        .into_iter()
        .flat_map(|phase| {
            saturated_rows(traj, phase)
                .into_iter()
                .map(move |(j, name)| (phase, j, name))
        })
        .collect();
    let n = rows.len();
    let top = n as f64 - 0.5;
    chart = chart.with(heel_strike_marker(traj, step, -0.5, top));
    for (row, (phase, j, name)) in rows.into_iter().enumerate() {
        let y = (n - 1 - row) as f64;
        let pts = bars(traj, y, |p| p.phase == phase && p.saturated.contains(&j));
        let (label, color, tag) = match phase {
            Phase::Ssp => ("single support (SSP)", BLUE, "SSP"),
            Phase::Dsp => ("double support (DSP)", RED, "DSP"),
        };
        chart = chart.with(Series::new(label, pts, Style::Bold, color));
        chart.rows.push((y, format!("{tag}: {name}")));
    }
    let t_end = traj.samples.last().map_or(1.0, |p| p.t);
    chart.x_range = Some((-0.01 * t_end, 1.02 * t_end));
    chart.y_range = Some((-0.6, top + 0.1));
    chart
}

/// The posture of one sample as a polyline: stance foot, stance leg, trunk, swing leg and
/// swing foot.
fn posture(step: &Step, p: &stride_biped::Sample) -> Vec<(f64, f64)> {
    let robot = step.robot();
    let pts = kinematics::points(robot, &p.q);
    let trunk_top =
        pts.hip + nalgebra::Vector2::new(p.q[3].sin(), p.q[3].cos()) * robot.links.trunk.length;
    [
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
    ]
    .iter()
    .map(|v| (v.x, v.y))
    .collect()
}

/// Fig. 18: stick diagram of the step at equal time intervals.
fn stick_chart(step: &Step, traj: &Trajectory) -> Chart {
    let frames = 12;
    let mut chart = Chart::new(
        &format!(
            "Fig. 18: stick diagram, {} postures at equal time intervals",
            frames + 1
        ),
        "x (m)",
        "z (m)",
    );
    chart.equal_aspect = true;
    let times: Vec<f64> = traj.samples.iter().map(|p| p.t).collect();
    let postures = frame_samples(&times, frames)
        .into_iter()
        .map(|k| {
            let p = &traj.samples[k];
            let (label, color) = match p.phase {
                Phase::Ssp => ("single support (SSP)", BLUE),
                Phase::Dsp => ("double support (DSP)", RED),
            };
            Posture {
                label: label.to_string(),
                line: posture(step, p),
                color,
            }
        })
        .collect();
    with_postures(chart, postures)
}

/// For each of `frames + 1` instants at equal intervals of `[0, times.last()]`, the index of
/// the sample nearest to it (`times` the samples' times): the postures of a stick diagram.
pub(crate) fn frame_samples(times: &[f64], frames: usize) -> Vec<usize> {
    let t_end = times.last().copied().unwrap_or(0.0);
    (0..=frames)
        .filter_map(|k| {
            let target = t_end * k as f64 / frames as f64;
            (0..times.len()).min_by(|&a, &b| {
                (times[a] - target)
                    .abs()
                    .total_cmp(&(times[b] - target).abs())
            })
        })
        .collect()
}

/// One posture of a stick diagram.
pub(crate) struct Posture {
    /// Its legend entry.
    pub(crate) label: String,
    /// The polyline of the robot's links (points that are not finite break it).
    pub(crate) line: Vec<(f64, f64)>,
    /// Its colour.
    pub(crate) color: usize,
}

/// `chart` with the stick `postures` and the ground line under their extent.
pub(crate) fn with_postures(mut chart: Chart, postures: Vec<Posture>) -> Chart {
    let (mut x_lo, mut x_hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for p in postures {
        for &(x, _) in p.line.iter().filter(|(x, _)| x.is_finite()) {
            (x_lo, x_hi) = (x_lo.min(x), x_hi.max(x));
        }
        chart = chart.with(Series::new(&p.label, p.line, Style::Line, p.color));
    }
    if x_lo.is_finite() {
        let pad = 0.05 * (x_hi - x_lo);
        chart = chart.with(Series::new(
            "ground",
            vec![(x_lo - pad, 0.0), (x_hi + pad, 0.0)],
            Style::Dashed,
            GREY,
        ));
    }
    chart
}

/// Colours of the lines of a sweep, one per `(s_c, mu)`, in grid order.
pub(crate) const SERIES_COLORS: [usize; 8] = [BLUE, ORANGE, GREEN, PURPLE, BROWN, PINK, CYAN, RED];

/// The `(s_c, mu)` values of `points` in order of first appearance.
fn series_keys(points: &[SweepPoint]) -> Vec<(f64, f64)> {
    let mut keys: Vec<(f64, f64)> = Vec::new();
    for p in points {
        if !keys.contains(&(p.s_c, p.mu)) {
            keys.push((p.s_c, p.mu));
        }
    }
    keys
}

/// One line of a speed-against-step-length figure.
#[derive(Debug, Clone, Default)]
pub(crate) struct SpeedLine {
    /// The legend entry.
    pub label: String,
    /// `(step length, speed)` of the certified points, in increasing step length.
    pub certified: Vec<(f64, f64)>,
    /// Step lengths of the points without a certified step.
    pub failed: Vec<f64>,
    /// `(step length, speed)` of the refined fastest steps.
    pub fastest: Vec<(f64, f64)>,
}

impl SpeedLine {
    /// The line of `points` (any order) whose key `key_of` is `key`: their step lengths and
    /// certified speeds (`None` when not certified).
    pub fn of<P, K: PartialEq>(
        label: String,
        points: &[P],
        key: &K,
        key_of: impl Fn(&P) -> K,
        at: impl Fn(&P) -> (f64, Option<f64>),
    ) -> SpeedLine {
        let mut mine: Vec<(f64, Option<f64>)> = points
            .iter()
            .filter(|p| key_of(p) == *key)
            .map(at)
            .collect();
        mine.sort_by(|a, b| a.0.total_cmp(&b.0));
        SpeedLine {
            label,
            certified: mine
                .iter()
                .filter_map(|&(d, v)| v.map(|v| (d, v)))
                .collect(),
            failed: mine
                .iter()
                .filter(|(_, v)| v.is_none())
                .map(|&(d, _)| d)
                .collect(),
            fastest: Vec::new(),
        }
    }

    /// The series of the line: through its certified points and their markers, crosses at
    /// `fail_y` for the others, and a triangle at each refined fastest step.
    fn series(&self, color: usize, fail_y: f64) -> [Series; 4] {
        let failed = self.failed.iter().map(|&d| (d, fail_y)).collect();
        [
            Series::new(&self.label, self.certified.clone(), Style::Line, color),
            Series::new(&self.label, self.certified.clone(), Style::Points, color),
            Series::new("", failed, Style::Crosses, color),
            Series::new("", self.fastest.clone(), Style::Triangles, color),
        ]
    }
}

/// The line of Fig. 19 of the points of `key = (s_c, mu)`, with its refined fastest steps.
fn sweep_line(points: &[SweepPoint], refined: &[Best], key: (f64, f64)) -> SpeedLine {
    let label = format!("s_c = {}, mu = {}", Num(key.0), Num(key.1));
    let at = |p: &SweepPoint| (p.step_length_m, p.certified_speed());
    let mut line = SpeedLine::of(label, points, &key, |p| (p.s_c, p.mu), at);
    line.fastest = refined
        .iter()
        .map(|b| &b.fastest)
        .filter(|f| (f.s_c, f.mu) == key)
        .filter_map(|f| f.certified_speed().map(|v| (f.step_length_m, v)))
        .collect();
    line
}

/// Fig. 19 of a sweep, written into `dir`.
pub fn speed_figure(
    dir: &Path,
    points: &[SweepPoint],
    refined: &[Best],
    best: Option<&SweepPoint>,
) -> Result<Figure> {
    write(
        dir,
        "speed_vs_step_length",
        &speed_chart(points, refined, best),
    )
}

/// Fig. 19: walking speed against step length from a sweep, one line per `(s_c, mu)`
/// through its certified points; the other points are crosses under the axis, a row per
/// line (so that lines failing at the same step length do not hide each other), each
/// refined fastest step a triangle and the fastest of the sweep ringed.
pub fn speed_chart(points: &[SweepPoint], refined: &[Best], best: Option<&SweepPoint>) -> Chart {
    let lines: Vec<SpeedLine> = series_keys(points)
        .into_iter()
        .map(|key| sweep_line(points, refined, key))
        .collect();
    let best = best.and_then(|b| b.certified_speed().map(|v| (b.step_length_m, v)));
    speed_lines_chart("Fig. 19: walking speed vs step length", &lines, best)
}

/// A chart of walking speed against step length titled `title`: each of `lines` through
/// its certified points, its other points crosses under the axis (a row per line, so that
/// lines failing at the same step length do not hide each other), its refined fastest
/// steps triangles, and `best` (step length, speed) ringed.
pub(crate) fn speed_lines_chart(
    title: &str,
    lines: &[SpeedLine],
    best: Option<(f64, f64)>,
) -> Chart {
    let mut chart = Chart::new(title, "step length D_s (m)", "speed (km/h)");
    let top = lines
        .iter()
        .flat_map(|l| l.certified.iter().chain(&l.fastest))
        .map(|&(_, v)| v)
        .fold(0.0, f64::max)
        .max(0.5);
    let row = 0.04 * top;
    let mut markers = Vec::new();
    for (i, line) in lines.iter().enumerate() {
        let color = SERIES_COLORS[i % SERIES_COLORS.len()];
        let [line, dots, failed, fastest] = line.series(color, -row * (i + 1) as f64);
        chart = chart.with(line).with(dots);
        markers.extend([failed, fastest]);
    }
    let legend_only = |label: &str, style: Style| Series::key(label, style, BLACK);
    if lines.iter().any(|l| !l.failed.is_empty()) {
        chart = chart.with(legend_only("no certified step (under 0)", Style::Crosses));
    }
    if lines.iter().any(|l| !l.fastest.is_empty()) {
        chart = chart.with(legend_only("fastest, refined to 1 mm", Style::Triangles));
    }
    chart.series.extend(markers);
    if let Some(v) = best {
        chart = chart.with(Series::new(
            "fastest of the sweep",
            vec![v],
            Style::Rings,
            BLACK,
        ));
    }
    chart.y_range = Some((-row * (lines.len() as f64 + 0.7), 1.05 * top));
    chart.y_floor = Some(0.0);
    chart
}

/// The highest `sdot` Fig. 9 shows: the top of every curve, unless the NFB runs beyond
/// five times the higher of the solution's top and the NFB's median (an NFB bounded only by
/// the solver's box); `true` if some of the NFB is above it.
fn phase_plane_top(sol: &stride_biped::Solution) -> (f64, bool) {
    let pp = &sol.phase_plane;
    let mut nfb: Vec<f64> = pp
        .nfb
        .iter()
        .map(|n| n.b_max.max(0.0).sqrt())
        .filter(|v| v.is_finite())
        .collect();
    nfb.sort_by(f64::total_cmp);
    let solution = sol
        .trajectory
        .samples
        .iter()
        .map(|p| p.sdot)
        .fold(0.0_f64, f64::max);
    let median = nfb.get(nfb.len() / 2).copied().unwrap_or(0.0);
    let cap = 5.0 * solution.max(median).max(0.2);
    let highest = nfb.last().copied().unwrap_or(0.0).max(solution);
    if highest > cap {
        (cap, true)
    } else {
        (1.05 * highest.max(0.2), false)
    }
}

/// Fig. 9: the phase plane — NFB, lower boundary, critical points, branches, switching
/// curve and the solution, in `(s, sdot)`. The branches are drawn dashed over the
/// solution, so a branch the solution runs along stays visible.
fn phase_plane_chart(sol: &stride_biped::Solution) -> Chart {
    let pp = &sol.phase_plane;
    let (top, cut) = phase_plane_top(sol);
    let nfb_label = if cut {
        "NFB sdot_max(s) (beyond the top in places)"
    } else {
        "NFB sdot_max(s)"
    };
    let mut chart = Chart::new("Fig. 9: phase plane", "path parameter s", "sdot (1/s)")
        .with(Series::new(
            nfb_label,
            pp.nfb
                .iter()
                .map(|n| (n.s, n.b_max.max(0.0).sqrt()))
                .collect(),
            Style::Line,
            BLACK,
        ))
        .with(Series::new(
            "lower boundary sdot_min(s)",
            pp.nfb
                .iter()
                .map(|n| (n.s, n.b_min.max(0.0).sqrt()))
                .collect(),
            Style::Dashed,
            BROWN,
        ))
        .with(Series::new(
            "minimum-time solution",
            sol.trajectory
                .samples
                .iter()
                .map(|p| (p.s, p.sdot))
                .collect(),
            Style::Bold,
            BLUE,
        ));
    chart.series.extend(branch_series(pp));
    chart = chart.with(Series::new(
        "critical points",
        pp.critical_points.iter().map(|c| (c.s, c.sdot)).collect(),
        Style::Points,
        RED,
    ));
    chart = chart.with(Series::new(
        "switch points",
        sol.summary
            .switch_points
            .iter()
            .map(|c| (c.s, c.sdot))
            .collect(),
        Style::Triangles,
        PURPLE,
    ));
    if let Some(inf) = &sol.summary.infeasible {
        chart = chart.with(Series::new(
            &format!("no step: the band closes at s = {:.4}", inf.s),
            vec![(inf.s, 0.0), (inf.s, top)],
            Style::Dashed,
            GREY,
        ));
    }
    chart.x_range = Some((0.0, 1.0));
    chart.y_range = Some((0.0, top));
    chart
}

/// The branches of the switching curve and the start and end branches, one legend entry
/// for each role; a branch of a single point (a start or end speed that meets another
/// branch at once) is a marker.
fn branch_series(pp: &stride_phase::PhasePlane) -> Vec<Series> {
    pp.branches
        .iter()
        .map(|br| {
            let (label, point, color) = match br.role {
                stride_phase::BranchRole::Switching => (
                    "switching-curve branches",
                    "switching-curve branch (a point)",
                    ORANGE,
                ),
                stride_phase::BranchRole::Start => (
                    "start branch, from sdot(0)",
                    "start branch (a point at s = 0)",
                    GREEN,
                ),
                stride_phase::BranchRole::End => (
                    "end branch, to sdot(1)",
                    "end branch (a point at s = 1)",
                    PINK,
                ),
            };
            let points = br
                .nodes
                .iter()
                .map(|n| (n.s, n.b.max(0.0).sqrt()))
                .collect();
            if br.has_length() {
                Series::new(label, points, Style::Dashed, color)
            } else {
                Series::new(point, points, Style::Points, color)
            }
        })
        .collect()
}

/// Fig. 10: the sink/source function along the NFB in the paper's form,
/// `sddot/sdot - d sdot_max/ds = f / (2 sdot_max)` with `f = 2 a* - b_max'` (same sign as
/// `f`: positive at a sink, negative at a source).
fn sink_source_chart(sol: &stride_biped::Solution) -> Chart {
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
    let label = if vals.last().is_some_and(|&v| v > clip) {
        format!("on the NFB (beyond ±{} in places)", Num(clip.round()))
    } else {
        "on the NFB".to_string()
    };
    let mut chart = Chart::new(
        "Fig. 10: sink (f > 0) and source (f < 0) along the NFB",
        "path parameter s",
        "sddot/sdot - d sdot_max/ds (1/s)",
    )
    .with(Series::new(
        "0",
        vec![(0.0, 0.0), (1.0, 0.0)],
        Style::Dashed,
        GREY,
    ))
    .with(Series::new(&label, f, Style::Line, BLUE))
    .with(Series::new(
        "critical points",
        pp.critical_points.iter().map(|c| (c.s, 0.0)).collect(),
        Style::Points,
        RED,
    ));
    chart.x_range = Some((0.0, 1.0));
    chart.y_range = Some((-clip, clip));
    chart
}

/// The charts of a solved step (Figs. 9-18; Figs. 11-18 only when it is feasible), each
/// with its file stem.
pub fn step_charts(step: &Step, sol: &stride_biped::Solution) -> Vec<(String, Chart)> {
    let mut out = vec![
        ("fig09_phase_plane".to_string(), phase_plane_chart(sol)),
        ("fig10_sink_source".to_string(), sink_source_chart(sol)),
    ];
    if !sol.trajectory.samples.is_empty() {
        out.extend(trajectory_charts(step, &sol.trajectory));
    }
    out
}

/// Every figure of a solved step (Figs. 9-18) written into `dir`; Figs. 11-18 only when it
/// is feasible.
pub fn step_figures(dir: &Path, step: &Step, sol: &stride_biped::Solution) -> Result<Vec<Figure>> {
    step_charts(step, sol)
        .iter()
        .map(|(name, chart)| write(dir, name, chart))
        .collect()
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use std::collections::BTreeSet;
    use std::sync::OnceLock;

    use stride_biped::{solve_step, Solution, SolveOptions};
    use stride_dynamics::Robot;
    use stride_gait::Gait;
    use stride_sweep::PointStatus;

    use super::*;

    /// Example 1 (Table II robot, Table I pattern) and its solution, solved once.
    fn example1() -> &'static (Step, Solution) {
        static RUN: OnceLock<(Step, Solution)> = OnceLock::new();
        RUN.get_or_init(|| {
            let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data");
            let robot = Robot::from_path(&data.join("robots/table2.json")).unwrap();
            let gait = Gait::from_path(&data.join("gaits/example1.json")).unwrap();
            let step = Step::new(robot, gait).unwrap();
            let sol = solve_step(&step, &SolveOptions::default()).unwrap();
            (step, sol)
        })
    }

    fn charts() -> Vec<(String, Chart)> {
        let (step, sol) = example1();
        step_charts(step, sol)
    }

    fn chart(name: &str) -> Chart {
        charts().into_iter().find(|(n, _)| n == name).unwrap().1
    }

    fn point(d: f64, s_c: f64, mu: f64, v: Option<f64>) -> SweepPoint {
        SweepPoint {
            step_length_m: d,
            s_c,
            mu,
            step_time_s: v.map(|v| d / v * 3.6),
            speed_kmh: v,
            sdot_start: v.map(|_| 1.0),
            status: if v.is_some() {
                PointStatus::Ok
            } else {
                PointStatus::Infeasible
            },
            reason: None,
        }
    }

    /// A 3 x 2 x 2 grid: in grid order (`mu` slowest, step length fastest), the longest
    /// step infeasible for `s_c = 0.7`.
    fn grid() -> Vec<SweepPoint> {
        let mut out = Vec::new();
        for mu in [0.2, 0.3] {
            for s_c in [0.7, 0.8] {
                for (i, d) in [0.3, 0.4, 0.5].into_iter().enumerate() {
                    let v = 2.0 + d + s_c + mu;
                    let ok = !(s_c == 0.7 && i == 2);
                    out.push(point(d, s_c, mu, ok.then_some(v)));
                }
            }
        }
        out
    }

    fn all_charts() -> Vec<(String, Chart)> {
        let mut out = charts();
        out.push(("speed".to_string(), speed_chart(&grid(), &[], None)));
        out
    }

    #[test]
    fn every_series_drawn_is_explained_by_the_legend() {
        for (name, chart) in all_charts() {
            let legend = chart.legend();
            for s in chart.series.iter().filter(|s| !s.points.is_empty()) {
                if s.label.is_empty() {
                    assert!(
                        legend.iter().any(|e| e.color == s.color)
                            && legend.iter().any(|e| e.style == s.style),
                        "{name}: an unlabelled {:?} series of colour {} has no legend entry of \
                         its colour and of its style",
                        s.style,
                        s.color
                    );
                }
            }
        }
    }

    #[test]
    fn distinct_legend_entries_look_distinct() {
        for (name, chart) in all_charts() {
            let legend = chart.legend();
            let looks: BTreeSet<(usize, String)> = legend
                .iter()
                .map(|e| (e.color, format!("{:?}", e.style)))
                .collect();
            assert_eq!(looks.len(), legend.len(), "{name}: two entries look alike");
        }
        let fig9 = chart("fig09_phase_plane");
        let colours: BTreeSet<usize> = fig9.legend().iter().map(|e| e.color).collect();
        assert_eq!(colours.len(), fig9.legend().len(), "Fig. 9 reuses a colour");
    }

    #[test]
    fn fig9_shows_the_whole_nfb_and_every_kind_of_curve() {
        let (_, sol) = example1();
        let nfb_top = sol
            .phase_plane
            .nfb
            .iter()
            .map(|n| n.b_max.sqrt())
            .fold(0.0, f64::max);
        let fig9 = chart("fig09_phase_plane");
        let (_, top) = fig9.y_range.unwrap();
        assert!(top > nfb_top, "the NFB reaches {nfb_top}, the axis {top}");
        let labels: Vec<&str> = fig9.legend().iter().map(|e| e.label.as_str()).collect();
        for kind in [
            "NFB",
            "lower boundary",
            "solution",
            "switching-curve",
            "start branch",
            "end branch",
            "critical points",
            "switch points",
        ] {
            assert!(
                labels.iter().any(|l| l.contains(kind)),
                "no {kind} in {labels:?}"
            );
        }
        // The branches come after the solution, so one it runs along is drawn over it.
        let at = |label: &str| fig9.series.iter().position(|s| s.label.contains(label));
        assert!(at("end branch") > at("solution"));
    }

    #[test]
    fn fig17_names_a_row_for_each_saturated_constraint() {
        let (_, sol) = example1();
        let mut expected = BTreeSet::new();
        for p in &sol.trajectory.samples {
            for &j in &p.saturated {
                let tag = if p.phase == Phase::Ssp { "SSP" } else { "DSP" };
                expected.insert(format!("{tag}: {}", lambda_names(p.phase)[j]));
            }
        }
        let fig17 = chart("fig17_saturation");
        let rows: BTreeSet<String> = fig17.rows.iter().map(|(_, n)| n.clone()).collect();
        assert_eq!(rows, expected);
        let ys: BTreeSet<u64> = fig17.rows.iter().map(|(y, _)| y.to_bits()).collect();
        assert_eq!(ys.len(), fig17.rows.len(), "two rows at one height");
    }

    #[test]
    fn fig18_explains_single_and_double_support() {
        let fig18 = chart("fig18_stick_diagram");
        let colour_of = |label: &str| {
            fig18
                .legend()
                .iter()
                .find(|e| e.label == label)
                .map(|e| e.color)
        };
        let ssp = colour_of("single support (SSP)").unwrap();
        let dsp = colour_of("double support (DSP)").unwrap();
        assert_ne!(ssp, dsp);
        for s in fig18.series.iter().filter(|s| s.label.contains("support")) {
            let want = if s.label.contains("SSP") { ssp } else { dsp };
            assert_eq!(s.color, want);
        }
    }

    #[test]
    fn fig14_draws_the_total_beneath_the_forces() {
        let fig14 = chart("fig14_normal_forces");
        let at = |label: &str| fig14.series.iter().position(|s| s.label == label).unwrap();
        let total = at("total");
        assert_eq!(fig14.series[total].style, Style::Band);
        for force in ["stance heel", "stance toe", "front (swing) heel"] {
            assert!(at(force) > total, "{force} is drawn beneath the total");
        }
    }

    #[test]
    fn fig19_draws_one_line_per_series_with_its_own_points() {
        let points = grid();
        let chart = speed_chart(&points, &[], None);
        let lines: Vec<&Series> = chart
            .series
            .iter()
            .filter(|s| s.style == Style::Line)
            .collect();
        assert_eq!(lines.len(), 4);
        let colours: BTreeSet<usize> = lines.iter().map(|s| s.color).collect();
        assert_eq!(colours.len(), 4);
        for line in lines {
            let mine: Vec<(f64, f64)> = points
                .iter()
                .filter(|p| line.label == format!("s_c = {}, mu = {}", p.s_c, p.mu))
                .filter_map(|p| p.speed_kmh.map(|v| (p.step_length_m, v)))
                .collect();
            assert!(!mine.is_empty(), "{} names no series", line.label);
            assert_eq!(line.points, mine);
        }
        let labels: Vec<&str> = chart.legend().iter().map(|e| e.label.as_str()).collect();
        assert!(labels.contains(&"no certified step (under 0)"));
    }

    #[test]
    fn every_figure_has_a_numbered_caption() {
        let names: Vec<String> = charts().into_iter().map(|(n, _)| n).collect();
        assert_eq!(names.len(), 10);
        for (stem, text) in CAPTIONS {
            let number = stem
                .strip_prefix("fig")
                .and_then(|r| r.get(..2))
                .map_or(19, |n| n.parse::<u32>().unwrap());
            assert!(
                text.starts_with(&format!("Fig. {number} — ")),
                "{stem}: {text}"
            );
        }
        for name in names {
            assert!(caption(&name).is_some(), "{name} has no caption");
        }
    }
}
