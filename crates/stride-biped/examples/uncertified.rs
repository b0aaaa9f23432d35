//! The uncertified solve of the paper's Example 1 (`stride_biped::solve_uncertified`: the NI
//! solver, the trajectory and its exact check) for the comparison with toppra
//! (`benches/toppra_example1.py`, run by `cargo xtask bench`).
//!
//! - `uncertified polygons FILE [N]`: writes the Example 1 admissible regions at the `N + 1`
//!   points of `linspace(0, 1, N + 1)` (default `N = 1000`) as half-planes
//!   `a u + b x + c <= 0` (`u = sddot`, `x = sdot^2`), one CSV row `i,s,a,b,c` each, after a
//!   first line `# step_time sdot_start sdot_end` with stride's answer.
//! - `uncertified time ROUNDS [DS]`: runs the solve `ROUNDS` times (with the NI step `DS`,
//!   default that of `NiOptions::default()`) and prints the median time of one solve in
//!   seconds, then its step time.

use std::io::Write;
use std::path::Path;
use std::time::Instant;

use stride_biped::{solve_uncertified, Step};
use stride_dynamics::Robot;
use stride_gait::Gait;
use stride_phase::NiOptions;
use stride_polygon::Side;

type Res<T> = Result<T, Box<dyn std::error::Error>>;

fn example1() -> Res<Step> {
    let root = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."));
    let robot = Robot::from_path(&root.join("data/robots/table2.json"))?;
    let gait = Gait::from_path(&root.join("data/gaits/example1.json"))?;
    Ok(Step::new(robot, gait)?)
}

/// The half-planes `a u + b x + c <= 0` of the edges of the counter-clockwise polygon
/// `vertices` (inside on the left of each edge), each normalised to a unit normal.
fn half_planes(vertices: &[stride_polygon::Vertex]) -> Vec<[f64; 3]> {
    let n = vertices.len();
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let (p, q) = (vertices[i], vertices[(i + 1) % n]);
        let (da, db) = (q.a - p.a, q.b - p.b);
        let len = da.hypot(db);
        if len > 0.0 {
            out.push([db / len, -da / len, (da * p.b - db * p.a) / len]);
        }
    }
    out
}

fn polygons(file: &str, n: usize) -> Res<()> {
    let step = example1()?;
    let s_c = step.pattern().s_c();
    let sol = solve_uncertified(&step, &NiOptions::default())?;
    let sum = &sol.summary;
    let mut out = std::io::BufWriter::new(std::fs::File::create(file)?);
    writeln!(
        out,
        "# {} {} {}",
        sum.step_time_s.ok_or("no step time")?,
        sum.sdot_start.ok_or("no start speed")?,
        sum.sdot_end.ok_or("no end speed")?
    )?;
    for i in 0..=n {
        let s = i as f64 / n as f64;
        let side = if s < s_c { Side::Before } else { Side::After };
        for [a, b, c] in half_planes(step.region(s, side)?.vertices()) {
            writeln!(out, "{i},{s:e},{a:e},{b:e},{c:e}")?;
        }
    }
    out.flush()?;
    Ok(())
}

fn time(rounds: usize, ds: Option<f64>) -> Res<()> {
    let step = example1()?;
    let mut options = NiOptions::default();
    if let Some(ds) = ds {
        options.step = ds;
    }
    let mut times = Vec::with_capacity(rounds);
    let mut step_time = None;
    for _ in 0..rounds.max(1) {
        let start = Instant::now();
        let sol = std::hint::black_box(solve_uncertified(&step, &options)?);
        times.push(start.elapsed().as_secs_f64());
        step_time = sol.summary.step_time_s;
    }
    times.sort_by(f64::total_cmp);
    println!("{:e}", times[times.len() / 2]);
    println!("{:?}", step_time);
    Ok(())
}

fn main() -> Res<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: uncertified polygons FILE [N] | uncertified time ROUNDS [DS]";
    match args
        .iter()
        .map(String::as_str)
        .collect::<Vec<_>>()
        .as_slice()
    {
        ["polygons", file] => polygons(file, 1000),
        ["polygons", file, n] => polygons(file, n.parse()?),
        ["time", rounds] => time(rounds.parse()?, None),
        ["time", rounds, ds] => time(rounds.parse()?, Some(ds.parse()?)),
        _ => Err(usage.into()),
    }
}
