//! Smooth synthetic problems with tangent points, corners and a jump of the NFB, for the
//! agreement tests and the benchmark.

use std::f64::consts::PI;

use super::{before, upper, Field};
use stride_polygon::{Bound, Limit, Source};

/// A random problem: a tent `b <= c(s) -+ alpha (a - a0(s))` (vertex top), a box
/// `|a| <= box_a`, a tilted limit `b + beta a <= d(s)` (corners where it cuts the tent), and
/// optionally a breakpoint after which `c` is scaled (a jump of the NFB).
#[derive(Debug, Clone)]
pub struct Params {
    pub c0: f64,
    pub amps: [f64; 3],
    pub phases: [f64; 3],
    pub alpha: (f64, f64),
    pub a0: f64,
    pub box_a: f64,
    pub d: (f64, f64),
    pub beta: f64,
    pub jump: Option<(f64, f64)>,
}

impl Params {
    /// The field of these parameters.
    pub fn field(&self) -> Field {
        let p = self.clone();
        let c = move |s: f64, after: bool| {
            let base = p.c0
                + (0..3)
                    .map(|j| p.amps[j] * ((j + 1) as f64 * PI * s + p.phases[j]).sin())
                    .sum::<f64>();
            match p.jump {
                Some((_, scale)) if after => base * scale,
                _ => base,
            }
        };
        let s_c = self.jump.map(|j| j.0);
        let after = move |s: f64, side| s_c.is_some_and(|x| !before(s, side, x));
        let (a1, a2, a0) = (self.alpha.0, self.alpha.1, self.a0);
        let a0s = move |s: f64| a0 * (2.0 * PI * s).sin();
        let (d0, d1, beta, box_a) = (self.d.0, self.d.1, self.beta, self.box_a);
        let c1 = c;
        Field::new(&s_c.map_or(vec![], |x| vec![x]))
            .row(upper(0), move |s, side| {
                Some((a1, 1.0, c(s, after(s, side)) + a1 * a0s(s)))
            })
            .row(upper(1), move |s, side| {
                Some((-a2, 1.0, c1(s, after(s, side)) - a2 * a0s(s)))
            })
            .a_max(2, move |_| box_a)
            .a_min(2, move |_| -box_a)
            .row(
                Source::Row(Limit {
                    row: 3,
                    bound: Bound::Upper,
                }),
                move |s, _| Some((beta, 1.0, d0 + d1 * (3.0 * PI * s).cos())),
            )
    }
}

/// A fixed problem with corners, tangent points and a jump.
pub fn fixed() -> Params {
    Params {
        c0: 3.0,
        amps: [0.4, -0.3, 0.25],
        phases: [0.3, 1.7, 4.0],
        alpha: (0.8, 1.4),
        a0: 0.2,
        box_a: 2.0,
        d: (3.2, 0.6),
        beta: 0.5,
        jump: Some((0.7, 0.85)),
    }
}
