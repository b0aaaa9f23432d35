//! The acceleration a control applies and classical RK4 on `db/ds = 2 a(s, b)` under it:
//! the right-hand side and the step of the NI solver's integrator, public so that a profile
//! can be re-integrated between its samples with the solver's own scheme.

use stride_polygon::{Region, RegionBounds, Side, Source};

use crate::branch::Control;
use crate::dense::Knot;
use crate::field::RegionField;

/// The acceleration a [`Control`] applies at one `(s, b)`, and the constraint saturated by
/// it ([`control_acceleration`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Acceleration {
    /// `a = sddot`.
    pub a: f64,
    /// The constraint whose edge of the region bounds the slice there.
    pub saturated: Source,
}

/// The acceleration `control` applies at `b` in `region`: with `b` clamped into the band
/// `[b_min, b_max]` of the region, the slice `[a_min(b), a_max(b)]` of admissible
/// accelerations there, and
///
/// - [`Control::MaxAcceleration`]: `a = a_max(b)`,
/// - [`Control::MinAcceleration`]: `a = a_min(b)`,
/// - [`Control::FollowBoundary`]: `a = a_max(b)` as well. The acceleration that keeps the
///   motion on the upper boundary is `b_max'(s) / 2`, a slope in `s` that one region does
///   not hold (the nodes of a followable arc carry it); at the boundary itself it lies in
///   the slice, whose upper end this returns.
///
/// The clamp makes the right-hand side of `db/ds = 2 a` defined (and bounded) for stages
/// of a step that overshoot the band by round-off. `None` for an empty region.
///
/// ```
/// use stride_phase::polygon::{Constraints, Method, RegionBounds, SerialRows};
/// use stride_phase::{control_acceleration, Control};
///
/// // |sddot| <= 2: the slice is [-2, 2] at every speed.
/// let rows = SerialRows { c: vec![1.0], d: vec![0.0], e: vec![0.0], lo: vec![-2.0], hi: vec![2.0] };
/// let region = Constraints::Serial(rows)
///     .region(Method::Exact, RegionBounds::default())
///     .unwrap();
/// let max = control_acceleration(&region, 3.0, Control::MaxAcceleration).unwrap();
/// let min = control_acceleration(&region, 3.0, Control::MinAcceleration).unwrap();
/// assert_eq!((max.a, min.a), (2.0, -2.0));
/// ```
pub fn control_acceleration(region: &Region, b: f64, control: Control) -> Option<Acceleration> {
    let (lo, hi) = (region.b_min()?, region.b_max()?);
    let slice = region.slice(b.clamp(lo, hi))?;
    Some(match control {
        Control::MinAcceleration => Acceleration {
            a: slice.a_min,
            saturated: slice.at_min,
        },
        _ => Acceleration {
            a: slice.a_max,
            saturated: slice.at_max,
        },
    })
}

/// `db/ds = 2 a` of [`control_acceleration`], and the constraint saturated there.
pub(crate) fn rhs(region: &Region, b: f64, control: Control) -> Option<(f64, Source)> {
    control_acceleration(region, b, control).map(|acc| (2.0 * acc.a, acc.saturated))
}

/// One classical RK4 step of signed length `h` from `(b, db)`, with the regions at the
/// midpoint and the end; returns `b`, `db/ds` and the saturated constraint at the end
/// ([`rk4_step`]).
pub(crate) fn rk4(
    b: f64,
    db: f64,
    h: f64,
    mid: &Region,
    end: &Region,
    control: Control,
) -> Option<(f64, f64, Source)> {
    let k2 = rhs(mid, b + 0.5 * h * db, control)?.0;
    let k3 = rhs(mid, b + 0.5 * h * k2, control)?.0;
    let k4 = rhs(end, b + h * k3, control)?.0;
    let b1 = b + h / 6.0 * (db + 2.0 * k2 + 2.0 * k3 + k4);
    let (db1, src) = rhs(end, b1, control)?;
    Some((b1, db1, src))
}

/// One classical RK4 step on `db/ds = f(s, b) = 2 a(s, b)` under `control` (the right-hand
/// side of [`control_acceleration`]) from `from` to `s1` (either direction), `h = s1 - s0`:
///
/// ```text
/// k1 = 2 a0 (the acceleration of `from`, its first stage)
/// k2 = f(s0 + h/2, b0 + h/2 k1),  k3 = f(s0 + h/2, b0 + h/2 k2),  k4 = f(s1, b0 + h k3)
/// b1 = b0 + h/6 (k1 + 2 k2 + 2 k3 + k4),  a1 = a(s1, b1)
/// ```
///
/// with `mid` and `end` the regions at `s0 + h/2` and `s1`. This is the NI solver's step
/// (between the nodes of its grid). Returns the knot at `s1` and the constraint saturated
/// there; `None` if a region is empty.
pub fn rk4_step(
    from: Knot,
    s1: f64,
    mid: &Region,
    end: &Region,
    control: Control,
) -> Option<(Knot, Source)> {
    let (b1, db1, src) = rk4(from.b, 2.0 * from.a, s1 - from.s, mid, end, control)?;
    Some((Knot::new(s1, b1, 0.5 * db1), src))
}

/// Options of [`integrate_control`]. `#[non_exhaustive]`: build it from the default and the
/// `with_` methods.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct Rk4Options {
    /// Equal steps from the start to the end (default 16).
    pub intervals: usize,
    /// How many times a step may be halved while it ends outside the band (default 12:
    /// at most `2^12` sub-steps per step).
    pub max_halvings: u32,
    /// The bounds of the regions evaluated (default [`RegionBounds::default`]).
    pub bounds: RegionBounds,
}

impl Default for Rk4Options {
    fn default() -> Rk4Options {
        Rk4Options {
            intervals: 16,
            max_halvings: 12,
            bounds: RegionBounds::default(),
        }
    }
}

impl Rk4Options {
    /// These options with `intervals` equal steps (at least 1 is taken).
    pub fn with_intervals(mut self, intervals: usize) -> Rk4Options {
        self.intervals = intervals;
        self
    }

    /// These options with at most `max_halvings` halvings of a step.
    pub fn with_max_halvings(mut self, max_halvings: u32) -> Rk4Options {
        self.max_halvings = max_halvings;
        self
    }
}

/// `db/ds = 2 a(s, b)` under `control` integrated by [`rk4_step`] from `from` to `s_end`
/// (either direction) over `field` on `side` (the limit from that side at a breakpoint), in
/// `options.intervals` equal steps `h = (s_end - s0) / intervals`. A step that ends outside
/// the band `[b_min, b_max]` at its end is replaced by two of half its length, recursively,
/// up to `options.max_halvings` times: next to a corner of the NFB the extremal
/// acceleration can change by tens of percent within a short stretch of `s` (a stiff
/// equation), where a full step overshoots the NFB.
///
/// Returns the knots after each step, the last at `s_end` exactly; `None` if a region is
/// empty on the way; the field's error if it cannot evaluate a region.
pub fn integrate_control<F: RegionField + ?Sized>(
    field: &F,
    side: Side,
    from: Knot,
    s_end: f64,
    control: Control,
    options: &Rk4Options,
) -> Result<Option<Vec<Knot>>, F::Error> {
    let intervals = options.intervals.max(1);
    let h = (s_end - from.s) / intervals as f64;
    let mut knots = Vec::with_capacity(intervals);
    let mut knot = from;
    for k in 1..=intervals {
        let s1 = if k == intervals {
            s_end
        } else {
            from.s + h * k as f64
        };
        let step = HalvedStep {
            field,
            side,
            control,
            options,
        };
        let Some(next) = step.take(knot, s1, 0)? else {
            return Ok(None);
        };
        knot = next;
        knots.push(knot);
    }
    Ok(Some(knots))
}

/// The steps of [`integrate_control`], halved while they leave the band.
struct HalvedStep<'f, F: ?Sized> {
    field: &'f F,
    side: Side,
    control: Control,
    options: &'f Rk4Options,
}

impl<F: RegionField + ?Sized> HalvedStep<'_, F> {
    /// The step from `start` to `s1` at halving `depth`.
    fn take(&self, start: Knot, s1: f64, depth: u32) -> Result<Option<Knot>, F::Error> {
        let region = |s: f64| self.field.region(s, self.side, self.options.bounds);
        let mid = region(start.s + 0.5 * (s1 - start.s))?;
        let end = region(s1)?;
        let Some((full, _)) = rk4_step(start, s1, &mid, &end, self.control) else {
            return Ok(None);
        };
        let (Some(lo), Some(hi)) = (end.b_min(), end.b_max()) else {
            return Ok(None);
        };
        if depth >= self.options.max_halvings || (lo..=hi).contains(&full.b) {
            return Ok(Some(full));
        }
        let mid_s = 0.5 * (start.s + s1);
        let Some(half) = self.take(start, mid_s, depth + 1)? else {
            return Ok(None);
        };
        self.take(half, s1, depth + 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fields::FnField;
    use std::convert::Infallible;
    use stride_polygon::SerialRows;

    /// `|sddot| <= accel`.
    fn point_mass(accel: f64) -> impl RegionField {
        FnField::new(move |_s: f64, _side: Side| {
            Ok::<_, Infallible>(SerialRows {
                c: vec![1.0],
                d: vec![0.0],
                e: vec![0.0],
                lo: vec![-accel],
                hi: vec![accel],
            })
        })
    }

    #[test]
    fn constant_acceleration_is_integrated_exactly() {
        // b' = 2 a: b(s) = b0 + 2 a (s - s0), forward under a_max, backward under a_min.
        let field = point_mass(0.75);
        let opts = Rk4Options::default().with_intervals(5);
        let from = Knot::new(0.1, 0.2, 0.75);
        let knots = integrate_control(
            &field,
            Side::Before,
            from,
            0.9,
            Control::MaxAcceleration,
            &opts,
        )
        .unwrap()
        .unwrap();
        assert_eq!(knots.len(), 5);
        assert_eq!(knots[4].s, 0.9);
        for k in &knots {
            assert!((k.b - (0.2 + 1.5 * (k.s - 0.1))).abs() < 1e-14, "{k:?}");
            assert_eq!(k.a, 0.75);
        }
        let back = Knot::new(0.9, 1.0, -0.75);
        let knots = integrate_control(
            &field,
            Side::After,
            back,
            0.3,
            Control::MinAcceleration,
            &opts,
        )
        .unwrap()
        .unwrap();
        for k in &knots {
            // Backward from s = 0.9 under a = -0.75: b grows as s decreases.
            assert!((k.b - (1.0 + 1.5 * (0.9 - k.s))).abs() < 1e-14, "{k:?}");
        }
    }

    #[test]
    fn rk4_is_fourth_order_on_a_speed_dependent_acceleration() {
        // sddot = -sdot^2 + 1 (a = 1 - b, from the row a + b <= 1): b' = 2 (1 - b), so
        // b(s) = 1 - (1 - b0) exp(-2 (s - s0)); the error of one step falls 32-fold when
        // the step is halved (fifth order locally).
        let field = FnField::new(|_s: f64, _side: Side| {
            Ok::<_, Infallible>(SerialRows {
                c: vec![1.0],
                d: vec![1.0],
                e: vec![0.0],
                lo: vec![-10.0],
                hi: vec![1.0],
            })
        });
        let error = |h: f64| {
            let from = Knot::new(0.0, 0.2, 0.8);
            let opts = Rk4Options::default().with_intervals(1);
            let k = integrate_control(
                &field,
                Side::Before,
                from,
                h,
                Control::MaxAcceleration,
                &opts,
            )
            .unwrap()
            .unwrap()[0];
            (k.b - (1.0 - 0.8 * (-2.0 * h).exp())).abs()
        };
        let ratio = error(0.2) / error(0.1);
        assert!((28.0..36.0).contains(&ratio), "ratio {ratio}");
    }

    #[test]
    fn an_empty_region_ends_the_integration() {
        let field = FnField::new(|s: f64, _side: Side| {
            let hi = if s > 0.5 { -1.0 } else { 1.0 };
            // |sddot| <= 1, and beyond s = 0.5 a row that no point satisfies.
            Ok::<_, Infallible>(SerialRows {
                c: vec![1.0, 0.0],
                d: vec![0.0, 0.0],
                e: vec![0.0, 0.0],
                lo: vec![-1.0, -1.0],
                hi: vec![1.0, hi],
            })
        });
        let from = Knot::new(0.0, 1.0, 0.0);
        let opts = Rk4Options::default();
        let out = integrate_control(
            &field,
            Side::Before,
            from,
            1.0,
            Control::MaxAcceleration,
            &opts,
        );
        assert_eq!(out.unwrap(), None);
    }
}
