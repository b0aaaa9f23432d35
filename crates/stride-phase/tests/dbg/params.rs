#![allow(dead_code)]
use std::f64::consts::PI;
use super::common::{before, upper, Field};
use stride_polygon::{Bound, Limit, Source};
/// A random problem: a tent `b <= c(s) -+ alpha (a - a0(s))` (vertex top), a box
/// `|a| <= box_a`, a tilted limit `b + beta a <= d(s)` (corners where it cuts the tent), and
/// optionally a breakpoint after which `c` is scaled (a jump of the NFB).
#[derive(Debug, Clone)]
pub struct Params {
    c0: f64,
    amps: [f64; 3],
    phases: [f64; 3],
    alpha: (f64, f64),
    a0: f64,
    box_a: f64,
    d: (f64, f64),
    beta: f64,
    jump: Option<(f64, f64)>,
}

impl Params {
    pub fn field(&self) -> Field {
        let p = self.clone();
        let c = move |s: f64, after: bool| {
            let base = p.c0 + (0..3).map(|j| p.amps[j] * ((j + 1) as f64 * PI * s + p.phases[j]).sin()).sum::<f64>();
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
        let c1 = c.clone();
        Field::new(&s_c.map_or(vec![], |x| vec![x]))
            .row(upper(0), move |s, side| Some((a1, 1.0, c(s, after(s, side)) + a1 * a0s(s))))
            .row(upper(1), move |s, side| Some((-a2, 1.0, c1(s, after(s, side)) - a2 * a0s(s))))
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


pub fn case20() -> Params { Params { c0: 3.90773745004977, amps: [-0.4548837832093234, 0.01655257313491399, -0.06486278101353744], phases: [4.02543391776549, 4.192244927481717, 6.238985115153107], alpha: (1.9017576164006655, 1.1213308314708856), a0: 0.1544944307264234, box_a: 1.2799957625448914, d: (3.189487772409091, -0.5893290871198825), beta: 0.6643786368151414, jump: Some((0.6574816910340291, 1.0391798195924988)) } }
