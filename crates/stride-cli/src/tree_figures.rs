//! The figures of a tree robot's step (docs/own_robot.md), drawn with the chart toolkit and
//! the helpers of the 7-link figures: the phase-plane profile, the torque of every actuator
//! against its limit, the normal force of every contact point, the friction margin of every
//! contact and a stick diagram of the tree. Each is captioned "Fig. N — what it shows",
//! numbered in the order they are drawn.

use std::path::Path;

use anyhow::Result;
use nalgebra::Vector2;
use stride_biped::tree_trajectory::contact_load;
use stride_biped::{TreeSample, TreeSolution, TreeStep, TreeTrajectory};
use stride_dynamics::{Data, Description};
use stride_gait::Contact;
use stride_polygon::{RegionBounds, Side};

use crate::figures::{
    frame_samples, limit_lines, with_postures, write_captioned, Figure, Posture, SERIES_COLORS,
};
use crate::plot::palette::{BLACK, BLUE, CYAN, GREY};
use crate::plot::{Chart, Series, Style};

/// Postures of the stick diagram: this many equal time intervals (one more posture).
const STICK_INTERVALS: usize = 12;

/// The phase plane shows the NFB up to this multiple of the profile's highest `sdot^2`.
const NFB_CUT: f64 = 3.0;

/// The label of the dashed lines at the phase boundaries.
const PHASE_BOUNDARY: &str = "phase boundary";

/// The chart of one figure: file stem, caption without its number, chart.
type Drawn = (String, String, Chart);

/// `(t, f(sample))` of every sample.
fn series_t(traj: &TreeTrajectory, f: impl Fn(&TreeSample) -> f64) -> Vec<(f64, f64)> {
    traj.samples.iter().map(|p| (p.t, f(p))).collect()
}

/// The colour of the `k`-th of several lines.
fn colour(k: usize) -> usize {
    SERIES_COLORS[k % SERIES_COLORS.len()]
}

/// The points of `contact` by name, joined with ` + `.
fn contact_label(step: &TreeStep, contact: Contact) -> String {
    let points = step.model().contacts();
    let names: Vec<&str> = contact
        .points()
        .into_iter()
        .map(|p| points[p].name.as_str())
        .collect();
    names.join(" + ")
}

/// The legend text of phase `k`: its index and the points on the ground.
fn phase_label(step: &TreeStep, k: usize) -> String {
    let contacts = &step.path().phases()[k].contacts;
    let names: Vec<String> = contacts.iter().map(|c| contact_label(step, *c)).collect();
    format!("phase {k}: {}", names.join(", "))
}

/// Dashed vertical lines from `y0` to `y1` at the time each phase after the first begins
/// (its first sample), one legend entry.
fn phase_markers(traj: &TreeTrajectory, phases: usize, y0: f64, y1: f64) -> Vec<Series> {
    (1..phases)
        .filter_map(|k| traj.samples.iter().find(|p| p.phase >= k))
        .map(|p| {
            Series::new(
                PHASE_BOUNDARY,
                vec![(p.t, y0), (p.t, y1)],
                Style::Dashed,
                CYAN,
            )
        })
        .collect()
}

/// The NFB `b_max` at the `(s, side)` of every sample (NaN where the region is empty).
fn nfb(step: &TreeStep, traj: &TreeTrajectory) -> Vec<(f64, f64)> {
    traj.samples
        .iter()
        .map(|p| {
            let side = if p.phase == step.phase(p.s, Side::Before) {
                Side::Before
            } else {
                Side::After
            };
            let b = step
                .region_within(p.s, side, RegionBounds::default())
                .ok()
                .and_then(|r| r.b_max())
                .unwrap_or(f64::NAN);
            (p.s, b)
        })
        .collect()
}

/// The phase plane `(s, sdot^2)`: the minimum-time profile under the NFB `b_max(s)` (cut at
/// [`NFB_CUT`] times the profile's top where it runs higher), the phase boundaries at their
/// `s`.
fn profile_chart(step: &TreeStep, traj: &TreeTrajectory) -> Chart {
    let points: Vec<(f64, f64)> = traj
        .samples
        .iter()
        .map(|p| (p.s, p.sdot * p.sdot))
        .collect();
    let profile_top = points.iter().map(|p| p.1).fold(0.0, f64::max).max(1e-3);
    let boundary = nfb(step, traj);
    let nfb_top = boundary
        .iter()
        .map(|p| p.1)
        .filter(|b| b.is_finite())
        .fold(profile_top, f64::max);
    let cut = nfb_top > NFB_CUT * profile_top;
    let top = 1.05 * nfb_top.min(NFB_CUT * profile_top);
    let label = if cut {
        "NFB b_max(s) (beyond the top in places)"
    } else {
        "NFB b_max(s)"
    };
    let mut chart = Chart::new("phase plane", "path parameter s", "sdot^2 (1/s^2)")
        .with(Series::new(label, boundary, Style::Line, BLACK))
        .with(Series::new(
            "minimum-time profile sdot^2(s)",
            points,
            Style::Bold,
            BLUE,
        ));
    for s in step.path().breakpoints() {
        chart = chart.with(Series::new(
            PHASE_BOUNDARY,
            vec![(s, 0.0), (s, top)],
            Style::Dashed,
            CYAN,
        ));
    }
    chart.x_range = Some((0.0, 1.0));
    chart.y_range = Some((0.0, top));
    chart
}

/// The torque of actuator `k` against its limits over time.
fn torque_chart(step: &TreeStep, traj: &TreeTrajectory, k: usize) -> Chart {
    let a = &step.model().actuators()[k];
    let t_end = traj.samples.last().map_or(1.0, |p| p.t);
    let mut chart = Chart::new(
        &format!("torque of {}", a.name),
        "time t (s)",
        "torque (N m)",
    )
    .with(Series::new(
        &a.name,
        series_t(traj, |p| p.tau[k]),
        Style::Bold,
        BLUE,
    ));
    chart.series.extend(limit_lines(t_end, a.torque_limit));
    let phases = step.path().phases().len();
    chart
        .series
        .extend(phase_markers(traj, phases, -a.torque_limit, a.torque_limit));
    chart
}

/// The normal force of every contact point over time, with the weight.
fn normal_force_chart(step: &TreeStep, traj: &TreeTrajectory) -> Chart {
    let model = step.model();
    let weight = model.total_mass() * model.gravity();
    let mut chart = Chart::new(
        "normal ground reaction forces",
        "time t (s)",
        "normal force (N)",
    )
    .with(Series::new(
        "weight m g",
        series_t(traj, |_| weight),
        Style::Dashed,
        GREY,
    ));
    let mut top = weight;
    for (c, point) in model.contacts().iter().enumerate() {
        let line = series_t(traj, |p| p.contact_forces[c][0]);
        top = line.iter().map(|p| p.1).fold(top, f64::max);
        chart = chart.with(Series::new(&point.name, line, Style::Line, colour(c)));
    }
    let phases = step.path().phases().len();
    chart.series.extend(phase_markers(traj, phases, 0.0, top));
    chart
}

/// `mu N - |F_t|` of `contact` at sample `p`: the sum of its normal forces, the tangential
/// force at its first point; NaN when its phase does not hold it.
fn friction_margin(step: &TreeStep, contact: Contact, p: &TreeSample) -> f64 {
    let on = step.path().phases()[p.phase].contacts.contains(&contact);
    if !on {
        return f64::NAN;
    }
    let (normal, tangential) = contact_load(contact, &p.contact_forces);
    step.path().mu() * normal - tangential.abs()
}

/// The friction margin of every contact of the schedule over time.
fn friction_chart(step: &TreeStep, traj: &TreeTrajectory) -> Chart {
    let mut contacts: Vec<Contact> = Vec::new();
    for phase in step.path().phases() {
        for c in &phase.contacts {
            if !contacts.contains(c) {
                contacts.push(*c);
            }
        }
    }
    let mut chart =
        Chart::new("friction margins mu N - |F_t|", "time t (s)", "margin (N)").with(Series::new(
            "0: slipping below",
            series_t(traj, |_| 0.0),
            Style::Dashed,
            GREY,
        ));
    let mut top = 0.0_f64;
    for (k, &c) in contacts.iter().enumerate() {
        let line = series_t(traj, |p| friction_margin(step, c, p));
        top = line
            .iter()
            .map(|p| p.1)
            .filter(|v| v.is_finite())
            .fold(top, f64::max);
        chart = chart.with(Series::new(
            &contact_label(step, c),
            line,
            Style::Line,
            colour(k),
        ));
    }
    let phases = step.path().phases().len();
    chart.series.extend(phase_markers(traj, phases, 0.0, top));
    chart
}

/// The drawn end of a link without contact points whose children (if any) all hang at its
/// own joint (a trunk), in its frame: its `length` from the joint towards its centre of
/// mass (none when that is at the joint).
fn free_end(description: &Description, name: &str) -> Option<Vector2<f64>> {
    let link = description.links.iter().find(|l| l.name == name)?;
    let com = Vector2::new(link.com[0], link.com[1]);
    (com.norm() > 0.0).then(|| com * (link.length / com.norm()))
}

/// The posture at `q` as line segments (broken by NaN): each link from its joint to the
/// joints of its children and to its contact points, the contact points of a link joined
/// (a sole), a link that would draw nothing so from its joint along its length
/// ([`free_end`]).
fn posture(
    description: &Description,
    step: &TreeStep,
    data: &mut Data,
    q: &[f64],
) -> Vec<(f64, f64)> {
    let model = step.model();
    model.kinematics(data, q);
    let at = |link: usize, r: Vector2<f64>| model.point_position(data, link, r);
    let mut out = Vec::new();
    let mut segment = |a: Vector2<f64>, b: Vector2<f64>| {
        out.extend([(a.x, a.y), (b.x, b.y), (f64::NAN, f64::NAN)]);
    };
    for (k, name) in model.link_names().iter().enumerate() {
        let joint = at(k, Vector2::zeros());
        let children: Vec<usize> = (0..model.link_count())
            .filter(|&c| model.parent(c) == Some(k))
            .collect();
        let points: Vec<Vector2<f64>> = model
            .contacts()
            .iter()
            .filter(|c| c.link == k)
            .map(|c| at(k, c.position))
            .collect();
        for &c in &children {
            segment(joint, at(k, model.joint_position(c)));
        }
        for (i, &p) in points.iter().enumerate() {
            segment(joint, p);
            if i > 0 {
                segment(points[i - 1], p);
            }
        }
        let stub = children
            .iter()
            .all(|&c| model.joint_position(c).norm() == 0.0);
        if stub && points.is_empty() {
            if let Some(end) = free_end(description, name) {
                segment(joint, at(k, end));
            }
        }
    }
    out
}

/// The stick diagram of the tree at equal time intervals, coloured by phase.
fn stick_chart(description: &Description, step: &TreeStep, traj: &TreeTrajectory) -> Chart {
    let mut chart = Chart::new(
        &format!(
            "stick diagram, {} postures at equal time intervals",
            STICK_INTERVALS + 1
        ),
        "x (m)",
        "z (m)",
    );
    chart.equal_aspect = true;
    let mut data = Data::new(step.model());
    let times: Vec<f64> = traj.samples.iter().map(|p| p.t).collect();
    let postures = frame_samples(&times, STICK_INTERVALS)
        .into_iter()
        .map(|k| {
            let p = &traj.samples[k];
            let line = posture(description, step, &mut data, p.q.as_slice());
            Posture {
                label: phase_label(step, p.phase),
                line,
                color: colour(p.phase),
            }
        })
        .collect();
    with_postures(chart, postures)
}

/// The charts of a tree robot's step (none without one): file stem, caption (without its
/// number) and chart.
fn tree_charts(description: &Description, step: &TreeStep, traj: &TreeTrajectory) -> Vec<Drawn> {
    if traj.samples.is_empty() {
        return Vec::new();
    }
    let mut out: Vec<Drawn> = vec![(
        "phase_plane_profile".to_string(),
        "The phase plane (s, sdot^2): no motion is admissible above the NFB b_max(s), the \
         highest admissible sdot^2 at each s; the minimum-time profile (bold) runs beneath \
         it, the phase boundaries of the contact schedule dashed."
            .to_string(),
        profile_chart(step, traj),
    )];
    for (k, a) in step.model().actuators().iter().enumerate() {
        let mut stem = format!("torque_{}", file_safe(&a.name));
        if out.iter().any(|(s, _, _)| *s == stem) {
            stem = format!("{stem}_{}", k + 1);
        }
        out.push((
            stem,
            format!(
                "Torque of the actuator {} over the step, against its limits ±{} N m \
                 (dashed grey); the phase boundaries dashed.",
                a.name, a.torque_limit
            ),
            torque_chart(step, traj, k),
        ));
    }
    out.extend([
        (
            "normal_forces".to_string(),
            "Normal ground reaction force at every contact point (zero off the ground) and \
             the weight m g; each must stay at or above 0 while on the ground."
                .to_string(),
            normal_force_chart(step, traj),
        ),
        (
            "friction_margins".to_string(),
            "Friction margin mu N - |F_t| of every contact of the schedule while it holds \
             (a flat contact: the sum of its normal forces and its one tangential force): \
             the contact would slip where its margin fell below 0."
                .to_string(),
            friction_chart(step, traj),
        ),
        (
            "stick_diagram".to_string(),
            "Stick diagram of the step: the posture of the tree (each link from its joint to \
             its children's joints and its contact points) at equal time intervals, \
             coloured by the phase of the contact schedule."
                .to_string(),
            stick_chart(description, step, traj),
        ),
    ]);
    out
}

/// `name` with every character but ASCII letters, digits, `_` and `-` replaced by `_`.
fn file_safe(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// Every figure of a tree robot's step written into `dir` (none without a step), captioned
/// "Fig. N — ..." in order.
pub fn tree_figures(
    dir: &Path,
    description: &Description,
    step: &TreeStep,
    sol: &TreeSolution,
) -> Result<Vec<Figure>> {
    tree_charts(description, step, &sol.trajectory)
        .iter()
        .enumerate()
        .map(|(k, (name, caption, chart))| {
            write_captioned(dir, name, &format!("Fig. {} — {caption}", k + 1), chart)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use std::collections::BTreeSet;
    use std::sync::OnceLock;

    use stride_biped::{solve_tree_step, TreeSolveOptions};

    use super::*;

    fn data(path: &str) -> std::path::PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../data")
            .join(path)
    }

    /// Example 1 through the tree description, solved once (without the cross-check).
    fn example1() -> &'static (Description, TreeStep, TreeSolution) {
        static RUN: OnceLock<(Description, TreeStep, TreeSolution)> = OnceLock::new();
        RUN.get_or_init(|| {
            let robot = data("robots/table2_tree.json");
            let step = TreeStep::read(&robot, &data("gaits/example1_knots.json")).unwrap();
            let options = TreeSolveOptions {
                cross_check: None,
                ..TreeSolveOptions::default()
            };
            let sol = solve_tree_step(&step, &options).unwrap();
            (Description::from_path(&robot).unwrap(), step, sol)
        })
    }

    #[test]
    fn every_legend_entry_is_distinct_and_every_series_labelled() {
        let (description, step, sol) = example1();
        let charts = tree_charts(description, step, &sol.trajectory);
        assert_eq!(charts.len(), 4 + step.model().actuators().len());
        for (name, _, chart) in &charts {
            assert!(
                chart
                    .series
                    .iter()
                    .all(|s| !s.label.is_empty() || s.points.is_empty()),
                "{name}: an unlabelled series"
            );
            let legend = chart.legend();
            let looks: BTreeSet<(usize, String)> = legend
                .iter()
                .map(|e| (e.color, format!("{:?}", e.style)))
                .collect();
            assert_eq!(looks.len(), legend.len(), "{name}: two entries look alike");
        }
    }

    /// The segments of a posture: pairs of points between the NaN breaks.
    fn segments(line: &[(f64, f64)]) -> Vec<[(f64, f64); 2]> {
        line.split(|p| p.0.is_nan())
            .filter(|s| !s.is_empty())
            .map(|s| [s[0], s[1]])
            .collect()
    }

    #[test]
    fn the_stick_diagram_draws_the_links_of_the_file_at_their_lengths() {
        let (description, step, sol) = example1();
        let mut data = Data::new(step.model());
        let q = &sol.trajectory.samples[100].q;
        let line = posture(description, step, &mut data, q.as_slice());
        let mut drawn: Vec<f64> = segments(&line)
            .iter()
            .map(|[a, b]| (a.0 - b.0).hypot(a.1 - b.1))
            .filter(|l| *l > 1e-12)
            .collect();
        // From the file alone: each joint on its parent, each contact point on its link,
        // the two points of a foot to each other, and the trunk (no contact, its children
        // at its joint) along its length.
        let norm = |v: [f64; 2]| v[0].hypot(v[1]);
        let mut want: Vec<f64> = description
            .links
            .iter()
            .filter_map(|l| l.joint.map(norm))
            .filter(|l| *l > 0.0)
            .collect();
        for link in &description.links {
            let points: Vec<[f64; 2]> = description
                .contacts
                .iter()
                .filter(|c| c.link == link.name)
                .map(|c| c.position)
                .collect();
            want.extend(points.iter().map(|&p| norm(p)));
            want.extend(
                points
                    .windows(2)
                    .map(|w| norm([w[1][0] - w[0][0], w[1][1] - w[0][1]])),
            );
        }
        want.push(
            description
                .links
                .iter()
                .find(|l| l.name == "trunk")
                .unwrap()
                .length,
        );
        drawn.sort_by(f64::total_cmp);
        want.sort_by(f64::total_cmp);
        assert_eq!(drawn.len(), want.len(), "{drawn:?} vs {want:?}");
        for (d, w) in drawn.iter().zip(&want) {
            assert!((d - w).abs() < 1e-12, "{drawn:?} vs {want:?}");
        }
    }

    #[test]
    fn the_profile_runs_under_the_nfb_and_touches_it() {
        let (_, step, sol) = example1();
        let boundary = nfb(step, &sol.trajectory);
        let mut closest = f64::INFINITY;
        for (p, (s, b_max)) in sol.trajectory.samples.iter().zip(&boundary) {
            assert_eq!(p.s, *s);
            let b = p.sdot * p.sdot;
            assert!(
                b <= b_max * (1.0 + 1e-6),
                "s {s}: sdot^2 {b} above b_max {b_max}"
            );
            closest = closest.min(b_max - b);
        }
        // A minimum-time profile meets the NFB somewhere (at a critical point).
        assert!(closest < 1e-3, "{closest}");
    }

    #[test]
    fn file_names_keep_only_safe_characters() {
        assert_eq!(file_safe("stance knee/2"), "stance_knee_2");
        assert_eq!(file_safe("swing-hip_1"), "swing-hip_1");
    }
}
