//! An independent model of any tree robot file for the tests: read straight from the JSON
//! text, each point written as the base plus rotated vectors with explicit `sin`/`cos`,
//! velocities by dual numbers. Nothing here calls the library's description or multibody
//! code.

use nalgebra::{DMatrix, DVector, Vector2};

use super::{data_path, Dual, Scalar};

/// One link as the test reads it.
#[derive(Debug, Clone)]
pub struct TreeLink {
    pub parent: Option<usize>,
    pub joint: (f64, f64),
    pub mass: f64,
    pub com: (f64, f64),
    pub inertia: f64,
}

/// A tree robot: links in file order, contact points `(link, (x, z))`, actuators
/// `(link, sign)` with `sign = +1` for a positive torque turning the child.
#[derive(Debug, Clone)]
pub struct Tree {
    pub g: f64,
    pub links: Vec<TreeLink>,
    pub contacts: Vec<(usize, (f64, f64))>,
    pub actuators: Vec<(usize, f64)>,
}

fn pair(v: &serde_json::Value) -> (f64, f64) {
    (v[0].as_f64().unwrap(), v[1].as_f64().unwrap())
}

impl Tree {
    /// Read `data/robots/<name>`, a tree file.
    pub fn load(name: &str) -> Tree {
        let text = std::fs::read_to_string(data_path(name)).unwrap();
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        let links_json = v["links"].as_array().unwrap();
        let index =
            |n: &serde_json::Value| links_json.iter().position(|l| l["name"] == *n).unwrap();
        let links = links_json
            .iter()
            .map(|l| TreeLink {
                parent: l.get("parent").map(index),
                joint: l.get("joint").map_or((0.0, 0.0), pair),
                mass: l["mass"].as_f64().unwrap(),
                com: pair(&l["com"]),
                inertia: l["inertia"].as_f64().unwrap(),
            })
            .collect();
        let contacts = v["contacts"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| (index(&c["link"]), pair(&c["position"])))
            .collect();
        let actuators = v["actuators"]
            .as_array()
            .unwrap()
            .iter()
            .map(|a| {
                let sign = if a.get("sense").is_some_and(|s| s == "parent") {
                    -1.0
                } else {
                    1.0
                };
                (index(&a["link"]), sign)
            })
            .collect();
        Tree {
            g: v["gravity"].as_f64().unwrap(),
            links,
            contacts,
            actuators,
        }
    }

    pub fn dof(&self) -> usize {
        self.links.len() + 2
    }

    /// The vector `u` of link `k`'s frame in the ground frame: `R(q_k) u`.
    fn turn<S: Scalar>(q: &[S], k: usize, u: (f64, f64)) -> (S, S) {
        let (s, c) = (q[k].sin(), q[k].cos());
        (c * u.0 + s * u.1, c * u.1 - s * u.0)
    }

    /// The joint point of link `k` (the base origin for the base).
    fn origin<S: Scalar>(&self, q: &[S], k: usize) -> (S, S) {
        let n = self.links.len();
        match self.links[k].parent {
            None => (q[n], q[n + 1]),
            Some(p) => {
                let o = self.origin(q, p);
                let d = Self::turn(q, p, self.links[k].joint);
                (o.0 + d.0, o.1 + d.1)
            }
        }
    }

    /// The point `u` of link `k`.
    pub fn point<S: Scalar>(&self, q: &[S], k: usize, u: (f64, f64)) -> (S, S) {
        let o = self.origin(q, k);
        let d = Self::turn(q, k, u);
        (o.0 + d.0, o.1 + d.1)
    }

    /// Position and velocity of the point `u` of link `k` (dual numbers).
    pub fn point_velocity(
        &self,
        q: &[f64],
        qd: &[f64],
        k: usize,
        u: (f64, f64),
    ) -> (Vector2<f64>, Vector2<f64>) {
        let qa: Vec<Dual> = q.iter().zip(qd).map(|(&v, &d)| Dual { v, d }).collect();
        let (x, z) = self.point(&qa, k, u);
        (Vector2::new(x.v, z.v), Vector2::new(x.d, z.d))
    }

    pub fn contact(&self, q: &[f64], c: usize) -> Vector2<f64> {
        let (k, u) = self.contacts[c];
        let (x, z) = self.point(q, k, u);
        Vector2::new(x, z)
    }

    pub fn contact_velocity(&self, q: &[f64], qd: &[f64], c: usize) -> Vector2<f64> {
        let (k, u) = self.contacts[c];
        self.point_velocity(q, qd, k, u).1
    }

    pub fn kinetic(&self, q: &[f64], qd: &[f64]) -> f64 {
        self.links
            .iter()
            .enumerate()
            .map(|(k, l)| {
                let v = self.point_velocity(q, qd, k, l.com).1;
                0.5 * l.mass * v.norm_squared() + 0.5 * l.inertia * qd[k] * qd[k]
            })
            .sum()
    }

    pub fn potential(&self, q: &[f64]) -> f64 {
        self.links
            .iter()
            .enumerate()
            .map(|(k, l)| self.g * l.mass * self.point(q, k, l.com).1)
            .sum()
    }

    /// `M` as the Hessian of the kinetic energy in `qd`, by the polarisation identity with
    /// unit steps (exact: `T` is quadratic in `qd`).
    pub fn mass_matrix(&self, q: &[f64]) -> DMatrix<f64> {
        let n = self.dof();
        let unit = |i: usize| DVector::from_fn(n, |r, _| if r == i { 1.0 } else { 0.0 });
        let t = |v: DVector<f64>| self.kinetic(q, v.as_slice());
        DMatrix::from_fn(n, n, |i, j| {
            let (ei, ej) = (unit(i), unit(j));
            (t(&ei + &ej) - t(&ei - &ej) - t(&ej - &ei) + t(-&ei - &ej)) / 4.0
        })
    }

    /// `d/dt(∂T/∂qd) - ∂T/∂q + ∂V/∂q` at `qdd = 0` by central differences with step `h`
    /// (`∂T/∂qd` exact with unit steps).
    pub fn euler_lagrange(&self, q: &[f64], qd: &[f64], h: f64) -> DVector<f64> {
        let n = self.dof();
        let shift = |x: &[f64], d: &[f64], s: f64| -> Vec<f64> {
            x.iter().zip(d).map(|(a, b)| a + s * b).collect()
        };
        let unit =
            |i: usize| -> Vec<f64> { (0..n).map(|r| if r == i { 1.0 } else { 0.0 }).collect() };
        let p = |q: &[f64], i: usize| {
            let e = unit(i);
            (self.kinetic(q, &shift(qd, &e, 1.0)) - self.kinetic(q, &shift(qd, &e, -1.0))) / 2.0
        };
        DVector::from_fn(n, |i, _| {
            let dp_dt = (p(&shift(q, qd, h), i) - p(&shift(q, qd, -h), i)) / (2.0 * h);
            let e = unit(i);
            let (qp, qm) = (shift(q, &e, h), shift(q, &e, -h));
            let dt_dq = (self.kinetic(&qp, qd) - self.kinetic(&qm, qd)) / (2.0 * h);
            let dv_dq = (self.potential(&qp) - self.potential(&qm)) / (2.0 * h);
            dp_dt - dt_dq + dv_dq
        })
    }
}
