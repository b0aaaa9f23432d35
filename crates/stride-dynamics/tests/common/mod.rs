//! An independent model of the biped for the tests: parameters read straight from the JSON
//! text, every centre of mass written out with explicit `sin`/`cos`, velocities by
//! forward-mode automatic differentiation (dual numbers). Nothing here calls the library's
//! kinematics or dynamics.

// Each test binary uses a different part of this module; helpers panic on failure.
#![allow(dead_code, clippy::unwrap_used)]

use std::ops::{Add, Mul, Neg, Sub};

pub mod tree;

use stride_dynamics::{Coords, Robot};

/// Path of a data file of the repository.
pub fn data_path(name: &str) -> String {
    format!("{}/../../data/robots/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// The library's robot, for the code under test.
pub fn robot(name: &str) -> Robot {
    Robot::from_path(std::path::Path::new(&data_path(name))).unwrap()
}

/// All three robot files.
pub const ROBOTS: [&str; 3] = ["table2.json", "table3.json", "table2_sole_com.json"];

/// Link centres of mass (7) and heel/toe points (stance heel, stance toe, swing heel, swing
/// toe) as `(x, z)` pairs.
pub type ModelPoints<S> = ([(S, S); 7], [(S, S); 4]);

/// Parameters of the independent model, read from the JSON text by hand.
#[derive(Debug, Clone, Copy)]
pub struct Model {
    pub g: f64,
    pub m_foot: f64,
    pub m_shin: f64,
    pub m_thigh: f64,
    pub m_trunk: f64,
    pub i_foot: f64,
    pub i_shin: f64,
    pub i_thigh: f64,
    pub i_trunk: f64,
    pub l_shin: f64,
    pub l_thigh: f64,
    pub c_shin: f64,
    pub c_thigh: f64,
    pub c_trunk: f64,
    pub foot_forward: f64,
    pub foot_below: f64,
    pub heel: f64,
    pub toe: f64,
    pub sole: f64,
}

impl Model {
    pub fn load(name: &str) -> Model {
        let text = std::fs::read_to_string(data_path(name)).unwrap();
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        let f = |a: &str, b: &str| v["links"][a][b].as_f64().unwrap();
        let (foot_forward, foot_below) = match &v["links"]["foot"]["com"] {
            serde_json::Value::Array(a) => (a[0].as_f64().unwrap(), a[1].as_f64().unwrap()),
            other => (other.as_f64().unwrap(), 0.0),
        };
        Model {
            g: v["gravity"].as_f64().unwrap(),
            m_foot: f("foot", "mass"),
            m_shin: f("shin", "mass"),
            m_thigh: f("thigh", "mass"),
            m_trunk: f("trunk", "mass"),
            i_foot: f("foot", "inertia"),
            i_shin: f("shin", "inertia"),
            i_thigh: f("thigh", "inertia"),
            i_trunk: f("trunk", "inertia"),
            l_shin: f("shin", "length"),
            l_thigh: f("thigh", "length"),
            c_shin: f("shin", "com"),
            c_thigh: f("thigh", "com"),
            c_trunk: f("trunk", "com"),
            foot_forward,
            foot_below,
            heel: v["foot_geometry"]["heel"].as_f64().unwrap(),
            toe: v["foot_geometry"]["toe"].as_f64().unwrap(),
            sole: v["foot_geometry"]["height"].as_f64().unwrap(),
        }
    }

    pub fn total_mass(&self) -> f64 {
        2.0 * (self.m_foot + self.m_shin + self.m_thigh) + self.m_trunk
    }

    /// Masses and inertias in the order stance foot, shin, thigh, trunk, swing thigh,
    /// shin, foot.
    pub fn masses(&self) -> [f64; 7] {
        [
            self.m_foot,
            self.m_shin,
            self.m_thigh,
            self.m_trunk,
            self.m_thigh,
            self.m_shin,
            self.m_foot,
        ]
    }

    pub fn inertias(&self) -> [f64; 7] {
        [
            self.i_foot,
            self.i_shin,
            self.i_thigh,
            self.i_trunk,
            self.i_thigh,
            self.i_shin,
            self.i_foot,
        ]
    }

    /// Centres of mass of the seven links (stance foot .. swing foot), then the stance and
    /// swing heel and toe: a leg link pointing down with angle `t` runs along
    /// `(-sin t, -cos t)`, the trunk along `(sin t, cos t)`, and a foot point `(f, -b)` of
    /// the foot frame sits at `(f cos t - b sin t, -f sin t - b cos t)` from the ankle.
    pub fn positions<S: Scalar>(&self, q: &[S; 9]) -> ModelPoints<S> {
        let (x, z) = (q[7], q[8]);
        let down = |t: S, l: f64| (t.sin() * (-l), t.cos() * (-l));
        let foot = |t: S, f: f64, b: f64| (t.cos() * f - t.sin() * b, -(t.sin() * f) - t.cos() * b);
        let add = |p: (S, S), d: (S, S)| (p.0 + d.0, p.1 + d.1);

        let leg = |thigh: S, shin: S, ft: S| {
            let thigh_com = add((x, z), down(thigh, self.c_thigh));
            let knee = add((x, z), down(thigh, self.l_thigh));
            let shin_com = add(knee, down(shin, self.c_shin));
            let ankle = add(knee, down(shin, self.l_shin));
            let foot_com = add(ankle, foot(ft, self.foot_forward, self.foot_below));
            let heel = add(ankle, foot(ft, -self.heel, self.sole));
            let toe = add(ankle, foot(ft, self.toe, self.sole));
            (foot_com, shin_com, thigh_com, heel, toe)
        };
        let (sf, ss, st, sh, sto) = leg(q[2], q[1], q[0]);
        let (wf, ws, wt, wh, wto) = leg(q[4], q[5], q[6]);
        let trunk = (x + q[3].sin() * self.c_trunk, z + q[3].cos() * self.c_trunk);
        ([sf, ss, st, trunk, wt, ws, wf], [sh, sto, wh, wto])
    }

    /// Link centres of mass in f64.
    pub fn coms(&self, q: &Coords) -> [(f64, f64); 7] {
        let qa: [f64; 9] = std::array::from_fn(|i| q[i]);
        self.positions(&qa).0
    }

    /// Link centre-of-mass positions and velocities (by dual numbers).
    pub fn com_velocities(&self, q: &Coords, qd: &Coords) -> [((f64, f64), (f64, f64)); 7] {
        let qa: [Dual; 9] = std::array::from_fn(|i| Dual { v: q[i], d: qd[i] });
        self.positions(&qa)
            .0
            .map(|(px, pz)| ((px.v, pz.v), (px.d, pz.d)))
    }

    pub fn kinetic(&self, q: &Coords, qd: &Coords) -> f64 {
        let m = self.masses();
        let i = self.inertias();
        self.com_velocities(q, qd)
            .iter()
            .enumerate()
            .map(|(k, (_, v))| 0.5 * m[k] * (v.0 * v.0 + v.1 * v.1) + 0.5 * i[k] * qd[k] * qd[k])
            .sum()
    }

    pub fn potential(&self, q: &Coords) -> f64 {
        let m = self.masses();
        self.coms(q)
            .iter()
            .zip(m.iter())
            .map(|(p, mk)| self.g * mk * p.1)
            .sum()
    }

    /// Whole-body centre of mass.
    pub fn com(&self, q: &Coords) -> (f64, f64) {
        let m = self.masses();
        let (sx, sz) = self
            .coms(q)
            .iter()
            .zip(m.iter())
            .fold((0.0, 0.0), |a, (p, mk)| (a.0 + mk * p.0, a.1 + mk * p.1));
        (sx / self.total_mass(), sz / self.total_mass())
    }

    /// Linear momentum and angular momentum about the whole-body centre of mass (about
    /// `+y`: `(r x v)_y = z v_x - x v_z`).
    pub fn momenta(&self, q: &Coords, qd: &Coords) -> ((f64, f64), f64) {
        let m = self.masses();
        let i = self.inertias();
        let pv = self.com_velocities(q, qd);
        let mt = self.total_mass();
        let mut c = (0.0, 0.0);
        let mut p = (0.0, 0.0);
        for (k, (r, v)) in pv.iter().enumerate() {
            c.0 += m[k] * r.0 / mt;
            c.1 += m[k] * r.1 / mt;
            p.0 += m[k] * v.0;
            p.1 += m[k] * v.1;
        }
        let vc = (p.0 / mt, p.1 / mt);
        let mut l = 0.0;
        for (k, (r, v)) in pv.iter().enumerate() {
            let (rx, rz) = (r.0 - c.0, r.1 - c.1);
            let (vx, vz) = (v.0 - vc.0, v.1 - vc.1);
            l += m[k] * (rz * vx - rx * vz) + i[k] * qd[k];
        }
        (p, l)
    }
}

/// The arithmetic the independent kinematics needs.
pub trait Scalar:
    Copy + Add<Output = Self> + Sub<Output = Self> + Neg<Output = Self> + Mul<f64, Output = Self>
{
    fn sin(self) -> Self;
    fn cos(self) -> Self;
}

impl Scalar for f64 {
    fn sin(self) -> f64 {
        f64::sin(self)
    }
    fn cos(self) -> f64 {
        f64::cos(self)
    }
}

/// A dual number `v + d ε`, `ε^2 = 0`.
#[derive(Debug, Clone, Copy)]
pub struct Dual {
    pub v: f64,
    pub d: f64,
}

impl Add for Dual {
    type Output = Dual;
    fn add(self, o: Dual) -> Dual {
        Dual {
            v: self.v + o.v,
            d: self.d + o.d,
        }
    }
}

impl Sub for Dual {
    type Output = Dual;
    fn sub(self, o: Dual) -> Dual {
        Dual {
            v: self.v - o.v,
            d: self.d - o.d,
        }
    }
}

impl Neg for Dual {
    type Output = Dual;
    fn neg(self) -> Dual {
        Dual {
            v: -self.v,
            d: -self.d,
        }
    }
}

impl Mul<f64> for Dual {
    type Output = Dual;
    fn mul(self, k: f64) -> Dual {
        Dual {
            v: self.v * k,
            d: self.d * k,
        }
    }
}

impl Scalar for Dual {
    fn sin(self) -> Dual {
        Dual {
            v: self.v.sin(),
            d: self.d * self.v.cos(),
        }
    }
    fn cos(self) -> Dual {
        Dual {
            v: self.v.cos(),
            d: -self.d * self.v.sin(),
        }
    }
}

/// A small deterministic generator (SplitMix64) for reproducible random states.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed)
    }

    /// Uniform in `[0, 1)`.
    pub fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in `[lo, hi)`.
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// A random configuration: angles in `[-a, a]`, hip anywhere near `(0, 0.7)`.
    pub fn coords(&mut self, a: f64) -> Coords {
        let mut q = Coords::zeros();
        for i in 0..7 {
            q[i] = self.range(-a, a);
        }
        q[7] = self.range(-0.5, 0.5);
        q[8] = self.range(0.5, 0.9);
        q
    }

    /// A random velocity with components in `[-v, v]`.
    pub fn velocity(&mut self, v: f64) -> Coords {
        Coords::from_fn(|_, _| self.range(-v, v))
    }
}

/// A walking-like SSP posture: stance foot flat on the ground, stance leg leaning back
/// under a forward hip, knees bent forward, swing leg ahead, trunk slightly forward.
pub fn gait_like(model: &Model) -> Coords {
    let mut q = Coords::zeros();
    q[0] = 0.0;
    q[1] = 0.25;
    q[2] = 0.1;
    q[3] = 0.05;
    q[4] = -0.3;
    q[5] = -0.1;
    q[6] = 0.2;
    // Stance heel and toe on the ground (z = 0) with the stance ankle at x = 0.
    q[7] = model.l_thigh * q[2].sin() + model.l_shin * q[1].sin();
    q[8] = model.l_thigh * q[2].cos() + model.l_shin * q[1].cos() + model.sole;
    q
}
