//! One step of the biped as a producer of canonical constraints: the robot, the gait and
//! its walking pattern, and the admissible region at any `s` (docs/algorithm.md).

use faer::Mat;
use stride_dynamics::Robot;
use stride_gait::projection::{self, ConstraintRows, DspRows, SspRows};
use stride_gait::{AnyPath, Gait, GaitSpec, PathPoint, Phase, StepTerms};
use stride_polygon::{
    Constraints, FamilyView, Method, ParallelRows, Region, RegionBounds, SerialRows, SerialView,
    Side,
};

use crate::error::StepError;

/// A biped step: constant robot and gait, the walking pattern computed from them (the Table
/// I pattern or a knot path, [`AnyPath`]), and the construction used for the DSP region.
#[derive(Debug, Clone)]
pub struct Step {
    robot: Robot,
    gait: GaitSpec,
    pattern: AnyPath,
    method: Method,
}

impl Step {
    /// Assemble a step of a Table I gait; fails if the gait is invalid for this robot, out
    /// of reach ([`StepError::is_out_of_reach`]) or geometrically impossible
    /// ([`StepError::is_impossible_pattern`]): the walking pattern is checked along the
    /// whole step by [`stride_gait::WalkingPattern::new`].
    pub fn new(robot: Robot, gait: Gait) -> Result<Step, StepError> {
        gait.validate()?;
        Step::from_spec(robot, GaitSpec::Pattern(gait))
    }

    /// Assemble a step of a gait file of either kind; the path is built and checked by
    /// [`AnyPath::new`] (for a knot path, [`stride_gait::KnotPath::new`]).
    pub fn from_spec(robot: Robot, gait: GaitSpec) -> Result<Step, StepError> {
        robot.validate()?;
        let pattern = AnyPath::new(&robot, &gait)?;
        Ok(Step {
            robot,
            gait,
            pattern,
            method: Method::Exact,
        })
    }

    /// Use `method` for the DSP region (exact elimination by default).
    pub fn with_method(mut self, method: Method) -> Step {
        self.method = method;
        self
    }

    /// The robot.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// The gait, as read from its file.
    pub fn gait(&self) -> &GaitSpec {
        &self.gait
    }

    /// Step length, `s_c` and `mu` of the gait.
    pub fn terms(&self) -> StepTerms {
        self.gait.terms()
    }

    /// The walking pattern (the path interface of either producer).
    pub fn pattern(&self) -> &AnyPath {
        &self.pattern
    }

    /// The DSP region construction in use.
    pub fn method(&self) -> Method {
        self.method
    }

    /// The phase whose constraints hold at `s` on `side`: SSP before `s_c`, DSP after, and
    /// at `s_c` the one `side` names.
    pub fn phase(&self, s: f64, side: Side) -> Phase {
        let s_c = self.pattern.s_c();
        if s < s_c || (s == s_c && side == Side::Before) {
            Phase::Ssp
        } else {
            Phase::Dsp
        }
    }

    /// `q`, `q'`, `q''` at `s` in the phase of `(s, side)`.
    pub fn path_point(&self, s: f64, side: Side) -> Result<PathPoint, StepError> {
        Ok(self.pattern.point(s, self.phase(s, side))?)
    }

    /// The path point and its projected rows (Eqs 29-30) at `(s, side)`.
    pub fn rows(&self, s: f64, side: Side) -> Result<(PathPoint, ConstraintRows), StepError> {
        let (point, angles) = self.pattern.point_and_angles(s, self.phase(s, side))?;
        let rows = projection::rows_at(&self.robot, &self.pattern, &point, &angles)?;
        Ok((point, rows))
    }

    /// The canonical form at `(s, side)`: serial rows in SSP, the parallel form in DSP.
    pub fn constraints(&self, s: f64, side: Side) -> Result<Constraints, StepError> {
        let (_, rows) = self.rows(s, side)?;
        Ok(canonical(&rows))
    }

    /// The admissible region in the `(sddot, sdot^2)` plane at `(s, side)`, within the
    /// default [`RegionBounds`] ([`Step::region_within`]).
    pub fn region(&self, s: f64, side: Side) -> Result<Region, StepError> {
        self.region_within(s, side, RegionBounds::default())
    }

    /// The admissible region in the `(sddot, sdot^2)` plane at `(s, side)`, within `bounds`.
    ///
    /// The same region as [`Step::constraints`] followed by [`Constraints::region`], built
    /// from the fixed-size rows without copying them into the run-time-sized canonical form:
    /// the SSP rows as a [`SerialView`], and for the exact DSP region the solution family of
    /// [`DspRows::family`] (from the structure of `Abar`) as a [`FamilyView`], so that
    /// `Abar` is never factored. A DSP sample without a well-conditioned family, and the
    /// subset construction, go through the canonical form.
    pub fn region_within(
        &self,
        s: f64,
        side: Side,
        bounds: RegionBounds,
    ) -> Result<Region, StepError> {
        let (_, rows) = self.rows(s, side)?;
        self.region_of_rows(&rows, bounds)
    }

    /// The admissible region of the rows `rows` of this step, within `bounds`: the region
    /// of [`Step::region_within`] at the sample whose rows they are.
    pub fn region_of_rows(
        &self,
        rows: &ConstraintRows,
        bounds: RegionBounds,
    ) -> Result<Region, StepError> {
        let region = match (rows, self.method) {
            (ConstraintRows::Ssp(r), _) => SerialView {
                c: &r.cbar,
                d: &r.dbar,
                e: &r.ebar,
                lo: &r.lo,
                hi: &r.hi,
            }
            .region(bounds)?,
            (ConstraintRows::Dsp(r), Method::Exact) => match r.family() {
                Some(f) => {
                    let particular: [[f64; 3]; 10] =
                        std::array::from_fn(|j| [f.lambda_e[j], f.lambda_c[j], f.lambda_d[j]]);
                    FamilyView {
                        particular: &particular,
                        null: &f.null,
                        lo: &r.lo,
                        hi: &r.hi,
                    }
                    .region(bounds)?
                }
                None => canonical(rows).region(self.method, bounds)?,
            },
            (ConstraintRows::Dsp(_), Method::Subsets) => {
                canonical(rows).region(self.method, bounds)?
            }
        };
        Ok(region)
    }
}

/// The biped's rows in the generic canonical form of `stride-polygon`.
pub fn canonical(rows: &ConstraintRows) -> Constraints {
    match rows {
        ConstraintRows::Ssp(r) => Constraints::Serial(serial_rows(r)),
        ConstraintRows::Dsp(r) => Constraints::Parallel(parallel_rows(r)),
    }
}

/// SSP rows (Eq 29) as the serial form (Eq 40).
pub fn serial_rows(r: &SspRows) -> SerialRows {
    SerialRows {
        c: r.cbar.to_vec(),
        d: r.dbar.to_vec(),
        e: r.ebar.to_vec(),
        lo: r.lo.to_vec(),
        hi: r.hi.to_vec(),
    }
}

/// DSP rows (Eq 30) as the parallel form (Eq 41).
pub fn parallel_rows(r: &DspRows) -> ParallelRows {
    ParallelRows {
        c: r.c.to_vec(),
        d: r.d.to_vec(),
        e: r.e.to_vec(),
        abar: Mat::from_fn(9, 10, |i, j| r.abar[(i, j)]),
        lo: r.lo.to_vec(),
        hi: r.hi.to_vec(),
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use std::path::Path;

    use stride_polygon::{sample_grid, Vertex};

    use super::*;

    fn step(robot: &str, gait: &str) -> Step {
        let root = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."));
        let robot = Robot::from_path(&root.join(robot)).unwrap();
        let gait = Gait::from_path(&root.join(gait)).unwrap();
        Step::new(robot, gait).unwrap()
    }

    /// FNV-1a (64 bit) over the little-endian bytes of `bits`, continuing from `hash`.
    fn fnv1a(hash: u64, bits: impl IntoIterator<Item = u64>) -> u64 {
        bits.into_iter()
            .flat_map(u64::to_le_bytes)
            .fold(hash, |h, byte| {
                (h ^ u64::from(byte)).wrapping_mul(0x100000001b3)
            })
    }

    /// The bits of every number [`Step::rows`] returns at `(s, side)`, in a fixed order: the
    /// path point, the rows, and for DSP the solution family of [`DspRows::family`].
    fn row_bits(st: &Step, s: f64, side: Side) -> Vec<u64> {
        let (p, rows) = st.rows(s, side).unwrap();
        let mut out: Vec<f64> = vec![p.s];
        out.extend(p.q.iter().chain(&p.dq).chain(&p.ddq));
        match rows {
            ConstraintRows::Ssp(r) => {
                out.extend(r.cbar.iter().chain(&r.dbar).chain(&r.ebar));
                out.extend(r.lo.iter().chain(&r.hi));
                out.extend(r.u.iter().flat_map(|u| u.iter()));
            }
            ConstraintRows::Dsp(r) => {
                out.extend(r.c.iter().chain(&r.d).chain(&r.e).chain(r.abar.iter()));
                out.extend(r.lo.iter().chain(&r.hi).chain(r.stability_inverse.iter()));
                let f = r.family().unwrap();
                out.extend(f.lambda_c.iter().chain(&f.lambda_d).chain(&f.lambda_e));
                out.extend(&f.null);
            }
        }
        out.into_iter().map(f64::to_bits).collect()
    }

    /// Every number of the rows (and path point, and DSP family) at 401 points of the step
    /// and around `s_c`, on both sides, bit for bit against the digests of the same values
    /// from the code before the rows were made cheaper (commit 8cfa6a6, whose straightforward
    /// loops define the order of every floating-point operation): Examples 1 and 2, the sole
    /// COM robot and the knot gaits (same results to the last bit, signed zeros included).
    #[test]
    fn rows_are_bit_for_bit_those_of_the_reference() {
        let cases = [
            ("table2.json", "example1.json", 0xad8c_fac3_edb9_030d_u64),
            ("table3.json", "example2.json", 0x83e7_8cd3_d633_3451),
            (
                "table2_sole_com.json",
                "example1.json",
                0x66bc_d165_f2a6_5ddd,
            ),
            ("table2.json", "example1_knots.json", 0xa93d_1313_46cc_01b5),
            ("table3.json", "example2_knots.json", 0x8d68_09c9_96af_32c1),
            ("table2.json", "lean_knots.json", 0x7ad4_738e_6d9b_7971),
        ];
        let root = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../data"));
        for (robot, gait_file, want) in cases {
            let robot = Robot::from_path(&root.join("robots").join(robot)).unwrap();
            let gait = GaitSpec::from_path(&root.join("gaits").join(gait_file)).unwrap();
            let st = Step::from_spec(robot, gait).unwrap();
            let s_c = st.pattern().s_c();
            let around = [
                s_c,
                f64::from_bits(s_c.to_bits() + 1),
                f64::from_bits(s_c.to_bits() - 1),
            ];
            let grid = (0..=400).map(|i| f64::from(i) / 400.0).chain(around);
            let mut hash = 0xcbf2_9ce4_8422_2325;
            let mut phases = [0, 0];
            for s in grid {
                for side in [Side::Before, Side::After] {
                    hash = fnv1a(hash, row_bits(&st, s, side));
                    phases[usize::from(st.phase(s, side) == Phase::Dsp)] += 1;
                }
            }
            assert!(phases[0] > 100 && phases[1] > 100, "{phases:?}");
            assert_eq!(hash, want, "{gait_file}: {hash:#x}");
        }
    }

    /// The direct construction of [`Step::region`] against the canonical form factored by
    /// the polygon crate: the same polygon, edge for edge, to round-off.
    #[test]
    fn region_equals_the_region_of_the_canonical_form() {
        for (robot, gait) in [
            ("data/robots/table2.json", "data/gaits/example1.json"),
            ("data/robots/table3.json", "data/gaits/example2.json"),
        ] {
            let st = step(robot, gait);
            let mut dsp = 0;
            for (s, side) in sample_grid(200, &[st.pattern().s_c()]) {
                let direct = st.region(s, side).unwrap();
                let canonical = st
                    .constraints(s, side)
                    .unwrap()
                    .region(Method::Exact, RegionBounds::default())
                    .unwrap();
                let (xs, ys) = (direct.vertices(), canonical.vertices());
                assert_eq!(xs.len(), ys.len(), "s = {s}");
                let scale = 1.0 + canonical.b_max().unwrap_or(0.0);
                let close =
                    |x: &Vertex, y: &Vertex| (x.a - y.a).abs() + (x.b - y.b).abs() < 1e-9 * scale;
                // The same cyclic order; the first vertex may differ.
                let shift = ys.iter().position(|y| close(&xs[0], y)).unwrap();
                for (i, x) in xs.iter().enumerate() {
                    let y = &ys[(i + shift) % ys.len()];
                    assert!(close(x, y), "s = {s}");
                    assert_eq!(
                        (x.incoming, x.outgoing),
                        (y.incoming, y.outgoing),
                        "s = {s}"
                    );
                }
                if st.phase(s, side) == Phase::Dsp {
                    dsp += 1;
                }
            }
            assert!(dsp > 10);
        }
    }
}
