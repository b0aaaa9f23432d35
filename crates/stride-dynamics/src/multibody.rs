//! Generic planar multibody dynamics of a tree of links on a floating base, by the standard
//! recursive algorithms: `M(q)` by the composite rigid body algorithm, `h(q, qd)` (Coriolis,
//! centrifugal and gravity terms) by the recursive Newton-Euler algorithm, the actuation
//! matrix, and positions, Jacobians and `Jdot qd` of points on the links (docs/model.md,
//! "Generic planar multibody model").
//!
//! In the style of Pinocchio, a [`Model`] is constant and a [`Data`] holds every buffer one
//! state needs, allocated once by [`Data::new`]: the evaluations do not allocate. They panic
//! when a state vector does not have [`Model::dof`] entries or a `Data` belongs to another
//! model (programming errors; a robot file's errors are [`ModelError`]s of
//! [`Description::validate`]).
//!
//! Coordinates: `q = [θ_1 .. θ_n, x, z]`, the absolute angles of the links in the order of
//! the description, then the base origin `(x, z)`. For the 7-link biped of
//! [`Description::from_robot`] these are exactly the coordinates of [`crate::coords`]. The
//! algorithms run in the joint (relative) coordinates `q_r = T q` (`θ_r,k = θ_k - θ_parent(k)`,
//! the base angle and position unchanged), and their results are mapped back exactly with
//! the constant matrix `T`: `M = T^T M_r T`, `h = T^T h_r`.

use nalgebra::{DMatrix, DVector, Matrix2xX, Matrix3, Vector2, Vector3};

use crate::description::{Description, TorqueSense};
use crate::error::ModelError;
use crate::params::Robot;

/// An actuated joint of a [`Model`].
#[derive(Debug, Clone, PartialEq)]
pub struct Actuator {
    /// Name of the actuator.
    pub name: String,
    /// Index of the link whose joint it drives.
    pub link: usize,
    /// Symmetric torque limit in N m.
    pub torque_limit: f64,
}

/// A named contact point of a [`Model`].
#[derive(Debug, Clone, PartialEq)]
pub struct ContactPoint {
    /// Name of the point.
    pub name: String,
    /// Index of the link that carries it.
    pub link: usize,
    /// Position in the link's frame, in m.
    pub position: Vector2<f64>,
}

/// The constant model of a planar tree robot, built from a validated [`Description`].
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    name: String,
    gravity: f64,
    link_names: Vec<String>,
    base: usize,
    /// Links with every parent before its children, the base first.
    order: Vec<usize>,
    parent: Vec<Option<usize>>,
    joint: Vec<Vector2<f64>>,
    mass: Vec<f64>,
    com: Vec<Vector2<f64>>,
    inertia: Vec<f64>,
    actuators: Vec<Actuator>,
    contacts: Vec<ContactPoint>,
    actuation: DMatrix<f64>,
}

fn vec2(v: [f64; 2]) -> Vector2<f64> {
    Vector2::new(v[0], v[1])
}

/// `R(θ) u` with `(sin θ, cos θ) = (s, c)` (docs/model.md).
#[inline]
fn rotate(s: f64, c: f64, u: Vector2<f64>) -> Vector2<f64> {
    Vector2::new(u.x * c + u.y * s, -u.x * s + u.y * c)
}

/// The motion cross product `v × m` of planar spatial vectors `[ω, v_x, v_z]`.
#[inline]
fn cross_motion(v: &Vector3<f64>, m: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(0.0, v[0] * m[2] - m[0] * v[2], -v[0] * m[1] + m[0] * v[1])
}

/// The force cross product `v ×* f` of a planar spatial velocity and force `[n, f_x, f_z]`.
#[inline]
fn cross_force(v: &Vector3<f64>, f: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(v[2] * f[1] - v[1] * f[2], v[0] * f[2], -v[0] * f[1])
}

impl Model {
    /// The model of a description, after [`Description::validate`].
    pub fn new(description: &Description) -> Result<Model, ModelError> {
        description.validate()?;
        let index = description.link_index();
        let order = description.tree_order(&index)?;
        let n = description.links.len();
        let parent: Vec<Option<usize>> = description
            .links
            .iter()
            .map(|l| l.parent.as_deref().and_then(|p| index.get(p).copied()))
            .collect();
        let base = order[0];
        let actuators: Vec<Actuator> = description
            .actuators
            .iter()
            .map(|a| Actuator {
                name: a.name.clone(),
                link: index[a.link.as_str()],
                torque_limit: a.torque_limit,
            })
            .collect();
        let mut actuation = DMatrix::zeros(n + 2, actuators.len());
        for (col, (a, spec)) in actuators.iter().zip(&description.actuators).enumerate() {
            let sign = match spec.sense {
                TorqueSense::Child => 1.0,
                TorqueSense::Parent => -1.0,
            };
            actuation[(a.link, col)] = sign;
            if let Some(p) = parent[a.link] {
                actuation[(p, col)] = -sign;
            }
        }
        Ok(Model {
            name: description.name.clone(),
            gravity: description.gravity,
            link_names: description.links.iter().map(|l| l.name.clone()).collect(),
            base,
            order,
            parent,
            joint: description
                .links
                .iter()
                .map(|l| vec2(l.joint.unwrap_or([0.0; 2])))
                .collect(),
            mass: description.links.iter().map(|l| l.mass).collect(),
            com: description.links.iter().map(|l| vec2(l.com)).collect(),
            inertia: description.links.iter().map(|l| l.inertia).collect(),
            actuators,
            contacts: description
                .contacts
                .iter()
                .map(|c| ContactPoint {
                    name: c.name.clone(),
                    link: index[c.link.as_str()],
                    position: vec2(c.position),
                })
                .collect(),
            actuation,
        })
    }

    /// The model of a 7-link [`Robot`], through [`Description::from_robot`]: its coordinates
    /// are those of [`crate::coords`].
    pub fn from_robot(robot: &Robot) -> Result<Model, ModelError> {
        Model::new(&Description::from_robot(robot))
    }

    /// Name of the robot.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Gravitational acceleration in m/s^2.
    pub fn gravity(&self) -> f64 {
        self.gravity
    }

    /// Number of generalised coordinates: one angle per link and the base position.
    pub fn dof(&self) -> usize {
        self.link_names.len() + 2
    }

    /// Number of links.
    pub fn link_count(&self) -> usize {
        self.link_names.len()
    }

    /// Names of the links, in coordinate order.
    pub fn link_names(&self) -> &[String] {
        &self.link_names
    }

    /// Index of the base link (its angle's coordinate).
    pub fn base(&self) -> usize {
        self.base
    }

    /// Parent of a link (`None` for the base).
    pub fn parent(&self, link: usize) -> Option<usize> {
        self.parent[link]
    }

    /// Position of a link's joint in its parent's frame (zero for the base).
    pub fn joint_position(&self, link: usize) -> Vector2<f64> {
        self.joint[link]
    }

    /// Mass of a link in kg.
    pub fn link_mass(&self, link: usize) -> f64 {
        self.mass[link]
    }

    /// Total mass in kg.
    pub fn total_mass(&self) -> f64 {
        self.mass.iter().sum()
    }

    /// The actuators, in the order of the torque vector.
    pub fn actuators(&self) -> &[Actuator] {
        &self.actuators
    }

    /// The contact points.
    pub fn contacts(&self) -> &[ContactPoint] {
        &self.contacts
    }

    /// Index of the contact point named `name`.
    pub fn contact_index(&self, name: &str) -> Option<usize> {
        self.contacts.iter().position(|c| c.name == name)
    }

    /// The actuation matrix `B` (`dof x actuators`) in absolute coordinates: the torque of
    /// the joint of link `k` with parent `p` does the virtual work `tau (dθ_k - dθ_p)`
    /// ([`TorqueSense::Child`]) or `tau (dθ_p - dθ_k)` ([`TorqueSense::Parent`]); the rows of
    /// `x` and `z` are zero.
    pub fn actuation_matrix(&self) -> &DMatrix<f64> {
        &self.actuation
    }

    /// The constant matrix `T` (`dof x dof`) of the joint coordinates `q_r = T q`: row `k`
    /// of a link with parent `p` is `e_k - e_p`; the rows of the base angle, `x` and `z` are
    /// those of the identity. (Allocates; for documentation and tests.)
    pub fn relative_map(&self) -> DMatrix<f64> {
        let mut t = DMatrix::identity(self.dof(), self.dof());
        for (k, p) in self.parent.iter().enumerate() {
            if let Some(p) = p {
                t[(k, *p)] = -1.0;
            }
        }
        t
    }
}

/// The buffers of one state of a [`Model`], allocated once; every evaluation writes into
/// them.
#[derive(Debug, Clone, PartialEq)]
pub struct Data {
    sin: Vec<f64>,
    cos: Vec<f64>,
    base_position: Vector2<f64>,
    /// Joint point of each link relative to the base origin (the base: zero).
    origin: Vec<Vector2<f64>>,
    /// Joint motion subspace `S_k` of each link's relative coordinate, in the ground-fixed
    /// frame whose origin is at the current base origin.
    subspace: Vec<Vector3<f64>>,
    /// Spatial inertia of each link in the same frame.
    body_inertia: Vec<Matrix3<f64>>,
    composite: Vec<Matrix3<f64>>,
    velocity: Vec<Vector3<f64>>,
    acceleration: Vec<Vector3<f64>>,
    force: Vec<Vector3<f64>>,
    relative_mass: DMatrix<f64>,
    scratch: DMatrix<f64>,
    mass: DMatrix<f64>,
    relative_force: DVector<f64>,
    generalized: DVector<f64>,
    /// `c`, `d`, `e` of the last [`Model::path_dynamics`].
    path: [DVector<f64>; 3],
}

impl Data {
    /// The buffers for `model`.
    pub fn new(model: &Model) -> Data {
        let (n, dof) = (model.link_count(), model.dof());
        Data {
            sin: vec![0.0; n],
            cos: vec![0.0; n],
            base_position: Vector2::zeros(),
            origin: vec![Vector2::zeros(); n],
            subspace: vec![Vector3::zeros(); n],
            body_inertia: vec![Matrix3::zeros(); n],
            composite: vec![Matrix3::zeros(); n],
            velocity: vec![Vector3::zeros(); n],
            acceleration: vec![Vector3::zeros(); n],
            force: vec![Vector3::zeros(); n],
            relative_mass: DMatrix::zeros(dof, dof),
            scratch: DMatrix::zeros(dof, dof),
            mass: DMatrix::zeros(dof, dof),
            relative_force: DVector::zeros(dof),
            generalized: DVector::zeros(dof),
            path: std::array::from_fn(|_| DVector::zeros(dof)),
        }
    }

    /// The inertia matrix of the last [`Model::mass_matrix`].
    pub fn mass_matrix(&self) -> &DMatrix<f64> {
        &self.mass
    }

    /// `(c, d, e)` of the last [`Model::path_dynamics`].
    pub fn path_terms(&self) -> (&DVector<f64>, &DVector<f64>, &DVector<f64>) {
        (&self.path[0], &self.path[1], &self.path[2])
    }

    /// The generalised forces of the last [`Model::bias`], [`Model::inverse_dynamics`] or
    /// [`Model::dynamics`].
    pub fn generalized_forces(&self) -> &DVector<f64> {
        &self.generalized
    }
}

impl Model {
    /// Positions, joint subspaces and spatial inertias at `q` (length [`Model::dof`]).
    ///
    /// Spatial vectors are planar Plücker coordinates `[ω, v_x, v_z]` (motions) and
    /// `[n_y, f_x, f_z]` (forces) in the ground-fixed frame whose origin is at the current
    /// base origin; the inertia of a link with mass `m`, centre of mass `c` and inertia
    /// `I_c` is `[[I_c + m|c|^2, m c_z, -m c_x], [m c_z, m, 0], [-m c_x, 0, m]]`.
    pub fn kinematics(&self, data: &mut Data, q: &[f64]) {
        assert_eq!(q.len(), self.dof(), "q has {} coordinates", self.dof());
        let n = self.link_count();
        data.base_position = Vector2::new(q[n], q[n + 1]);
        for &k in &self.order {
            let (s, c) = q[k].sin_cos();
            data.sin[k] = s;
            data.cos[k] = c;
            let origin = match self.parent[k] {
                None => Vector2::zeros(),
                Some(p) => data.origin[p] + rotate(data.sin[p], data.cos[p], self.joint[k]),
            };
            data.origin[k] = origin;
            data.subspace[k] = Vector3::new(1.0, -origin.y, origin.x);
            let r = origin + rotate(s, c, self.com[k]);
            let m = self.mass[k];
            data.body_inertia[k] = Matrix3::new(
                self.inertia[k] + m * r.norm_squared(),
                m * r.y,
                -m * r.x,
                m * r.y,
                m,
                0.0,
                -m * r.x,
                0.0,
                m,
            );
        }
    }

    /// `M(q)` by the composite rigid body algorithm, in absolute coordinates
    /// (`M = T^T M_r T`). Runs [`Model::kinematics`].
    pub fn mass_matrix<'a>(&self, data: &'a mut Data, q: &[f64]) -> &'a DMatrix<f64> {
        self.kinematics(data, q);
        self.composite_rigid_body(data);
        self.to_absolute_matrix(data);
        &data.mass
    }

    /// The joint-space inertia `M_r` in relative coordinates, after [`Model::kinematics`].
    fn composite_rigid_body(&self, data: &mut Data) {
        let n = self.link_count();
        let (x, z) = (n, n + 1);
        data.composite.copy_from_slice(&data.body_inertia);
        for &k in self.order.iter().rev() {
            if let Some(p) = self.parent[k] {
                let ck = data.composite[k];
                data.composite[p] += ck;
            }
        }
        let m = &mut data.relative_mass;
        for &k in &self.order {
            let f = data.composite[k] * data.subspace[k];
            m[(k, k)] = data.subspace[k].dot(&f);
            let mut j = k;
            while let Some(p) = self.parent[j] {
                let v = data.subspace[p].dot(&f);
                m[(k, p)] = v;
                m[(p, k)] = v;
                j = p;
            }
            m[(k, x)] = f[1];
            m[(x, k)] = f[1];
            m[(k, z)] = f[2];
            m[(z, k)] = f[2];
        }
        let total = &data.composite[self.base];
        m[(x, x)] = total[(1, 1)];
        m[(x, z)] = total[(1, 2)];
        m[(z, x)] = total[(2, 1)];
        m[(z, z)] = total[(2, 2)];
    }

    /// `M = T^T M_r T` (made exactly symmetric): with `T = I - sum_k e_k e_p(k)^T` over the non-base links, column
    /// `p` of `M_r T` is column `p` of `M_r` minus the columns of `p`'s children, and the
    /// same for the rows.
    fn to_absolute_matrix(&self, data: &mut Data) {
        let dof = self.dof();
        data.scratch.copy_from(&data.relative_mass);
        for (k, p) in self.parent.iter().enumerate() {
            if let Some(p) = *p {
                for r in 0..dof {
                    data.scratch[(r, p)] -= data.relative_mass[(r, k)];
                }
            }
        }
        data.mass.copy_from(&data.scratch);
        for (k, p) in self.parent.iter().enumerate() {
            if let Some(p) = *p {
                for c in 0..dof {
                    data.mass[(p, c)] -= data.scratch[(k, c)];
                }
            }
        }
        // The two triangles agree to round-off; take one so that M is exactly symmetric.
        for c in 0..dof {
            for r in c + 1..dof {
                data.mass[(c, r)] = data.mass[(r, c)];
            }
        }
    }

    /// `M(q)` and `h(q, qd)` at one state, sharing one [`Model::kinematics`]: afterwards
    /// [`Data::mass_matrix`] is [`Model::mass_matrix`] and [`Data::generalized_forces`] is
    /// [`Model::bias`].
    pub fn dynamics(&self, data: &mut Data, q: &[f64], qd: &[f64]) {
        assert_eq!(qd.len(), self.dof(), "qd has {} coordinates", self.dof());
        self.kinematics(data, q);
        self.composite_rigid_body(data);
        self.to_absolute_matrix(data);
        self.forward_pass(data, Some(qd), None);
        self.link_forces(data, true);
        self.backward_pass(data);
    }

    /// The equations of motion along a path `q(s)` with `q' = dq`, `q'' = ddq`
    /// (docs/model.md, "Path projection"): `c = M q'`, `d = M q'' + C(q, q') q'` and
    /// `e = G(q)`, three recursive Newton-Euler passes on one [`Model::kinematics`]
    /// (zero rates with accelerations `q'`; rates `q'` with accelerations `q''`, no gravity;
    /// gravity alone). Read them with [`Data::path_terms`].
    pub fn path_dynamics(&self, data: &mut Data, q: &[f64], dq: &[f64], ddq: &[f64]) {
        assert_eq!(dq.len(), self.dof(), "q' has {} coordinates", self.dof());
        assert_eq!(ddq.len(), self.dof(), "q'' has {} coordinates", self.dof());
        self.kinematics(data, q);
        self.newton_euler_into(data, None, Some(dq), false, 0);
        self.newton_euler_into(data, Some(dq), Some(ddq), false, 1);
        self.newton_euler_into(data, None, None, true, 2);
    }

    /// One Newton-Euler pass (rates, accelerations, gravity) after [`Model::kinematics`],
    /// its result copied to `data.path[slot]`.
    fn newton_euler_into(
        &self,
        data: &mut Data,
        rates: Option<&[f64]>,
        accelerations: Option<&[f64]>,
        gravity: bool,
        slot: usize,
    ) {
        self.forward_pass(data, rates, accelerations);
        self.link_forces(data, gravity);
        self.backward_pass(data);
        data.path[slot].copy_from(&data.generalized);
    }

    /// `h(q, qd) = C(q, qd) qd + G(q)` by the recursive Newton-Euler algorithm (the
    /// generalised forces that hold the robot at `qdd = 0`), in absolute coordinates.
    pub fn bias<'a>(&self, data: &'a mut Data, q: &[f64], qd: &[f64]) -> &'a DVector<f64> {
        self.inverse_dynamics(data, q, qd, None, true)
    }

    /// Inverse dynamics `M(q) qdd + C(q, qd) qd (+ G(q) with `gravity`)` by the recursive
    /// Newton-Euler algorithm; `qdd = None` is `qdd = 0`. With `q' , q''` of a path as
    /// `qd, qdd` and no gravity this is the path coefficient `d = M q'' + C(q, q') q'` of
    /// docs/model.md ("Path projection"). Runs [`Model::kinematics`].
    pub fn inverse_dynamics<'a>(
        &self,
        data: &'a mut Data,
        q: &[f64],
        qd: &[f64],
        qdd: Option<&[f64]>,
        gravity: bool,
    ) -> &'a DVector<f64> {
        assert_eq!(qd.len(), self.dof(), "qd has {} coordinates", self.dof());
        self.kinematics(data, q);
        self.forward_pass(data, Some(qd), qdd);
        self.link_forces(data, gravity);
        self.backward_pass(data);
        &data.generalized
    }

    /// The net force `f_k = I_k (a_k - a_g) + v_k ×* I_k v_k` on each link, with gravity as
    /// the uniform acceleration field `a_g = [0, 0, -g]` (or none).
    fn link_forces(&self, data: &mut Data, gravity: bool) {
        let g = if gravity { self.gravity } else { 0.0 };
        for &k in &self.order {
            let i = &data.body_inertia[k];
            let mut a = data.acceleration[k];
            a[2] += g;
            data.force[k] = i * a + cross_force(&data.velocity[k], &(i * data.velocity[k]));
        }
    }

    /// Spatial velocities and accelerations of the links for the rates `qd` and the
    /// accelerations `qdd` (`None`: zero; with `qdd = None` the accelerations are the
    /// velocity-product part).
    fn forward_pass(&self, data: &mut Data, qd: Option<&[f64]>, qdd: Option<&[f64]>) {
        let n = self.link_count();
        let vel = |i: usize| qd.map_or(0.0, |v| v[i]);
        let acc = |i: usize| qdd.map_or(0.0, |a| a[i]);
        for &k in &self.order {
            let (v, a) = match self.parent[k] {
                None => {
                    let (w, vx, vz) = (vel(k), vel(n), vel(n + 1));
                    // The base angle turns about the base origin, which moves at (vx, vz).
                    let s_dot = cross_motion(&Vector3::new(0.0, vx, vz), &data.subspace[k]);
                    (
                        Vector3::new(w, vx, vz),
                        s_dot * w + Vector3::new(acc(k), acc(n), acc(n + 1)),
                    )
                }
                Some(p) => {
                    let vp = data.velocity[p];
                    let s = data.subspace[k];
                    // The joint axis is fixed in the parent: dS/dt = v_p × S.
                    let s_dot = cross_motion(&vp, &s);
                    let (rate, rel_acc) = (vel(k) - vel(p), acc(k) - acc(p));
                    (
                        vp + s * rate,
                        data.acceleration[p] + s_dot * rate + s * rel_acc,
                    )
                }
            };
            data.velocity[k] = v;
            data.acceleration[k] = a;
        }
    }

    /// Accumulate the link forces towards the base, project them on the joint subspaces
    /// and map the relative generalised forces to absolute ones (`h = T^T h_r`).
    fn backward_pass(&self, data: &mut Data) {
        let n = self.link_count();
        for &k in self.order.iter().rev() {
            let f = data.force[k];
            data.relative_force[k] = data.subspace[k].dot(&f);
            if let Some(p) = self.parent[k] {
                data.force[p] += f;
            }
        }
        let fb = data.force[self.base];
        data.relative_force[n] = fb[1];
        data.relative_force[n + 1] = fb[2];
        data.generalized.copy_from(&data.relative_force);
        for (k, p) in self.parent.iter().enumerate() {
            if let Some(p) = *p {
                data.generalized[p] -= data.relative_force[k];
            }
        }
    }

    /// Ground-frame position of the point `r` (in the frame of `link`), after
    /// [`Model::kinematics`].
    pub fn point_position(&self, data: &Data, link: usize, r: Vector2<f64>) -> Vector2<f64> {
        data.base_position + data.origin[link] + rotate(data.sin[link], data.cos[link], r)
    }

    /// The Jacobian `∂p/∂q` (2 x dof) of the point `r` of `link` into `jacobian`, after
    /// [`Model::kinematics`]: the point is `(x, z) + sum_j R(θ_j) u_j` over the links `j`
    /// from `link` to the base (`u` the point on `link`, the child's joint position on the
    /// others), so column `j` is `R'(θ_j) u_j` and the `(x, z)` block is `I`.
    pub fn point_jacobian(
        &self,
        data: &Data,
        link: usize,
        r: Vector2<f64>,
        jacobian: &mut Matrix2xX<f64>,
    ) {
        assert_eq!(jacobian.ncols(), self.dof(), "the Jacobian has dof columns");
        jacobian.fill(0.0);
        let mut j = link;
        let mut u = r;
        loop {
            let w = rotate(data.sin[j], data.cos[j], u);
            jacobian[(0, j)] = w.y;
            jacobian[(1, j)] = -w.x;
            match self.parent[j] {
                Some(p) => {
                    u = self.joint[j];
                    j = p;
                }
                None => break,
            }
        }
        let n = self.link_count();
        jacobian[(0, n)] = 1.0;
        jacobian[(1, n + 1)] = 1.0;
    }

    /// The velocity part `Jdot(q, qd) qd = -sum_j R(θ_j) u_j qd_j^2` of the acceleration of
    /// the point `r` of `link` (`R'' = -R`), after [`Model::kinematics`].
    pub fn point_jdot_qd(
        &self,
        data: &Data,
        link: usize,
        r: Vector2<f64>,
        qd: &[f64],
    ) -> Vector2<f64> {
        let mut out = Vector2::zeros();
        let mut j = link;
        let mut u = r;
        loop {
            out -= rotate(data.sin[j], data.cos[j], u) * (qd[j] * qd[j]);
            match self.parent[j] {
                Some(p) => {
                    u = self.joint[j];
                    j = p;
                }
                None => return out,
            }
        }
    }

    /// Position of contact point `contact`, after [`Model::kinematics`].
    pub fn contact_position(&self, data: &Data, contact: usize) -> Vector2<f64> {
        let c = &self.contacts[contact];
        self.point_position(data, c.link, c.position)
    }

    /// Jacobian of contact point `contact` into `jacobian` (2 x dof), after
    /// [`Model::kinematics`].
    pub fn contact_jacobian(&self, data: &Data, contact: usize, jacobian: &mut Matrix2xX<f64>) {
        let c = &self.contacts[contact];
        self.point_jacobian(data, c.link, c.position, jacobian);
    }

    /// `Jdot qd` of contact point `contact`, after [`Model::kinematics`].
    pub fn contact_jdot_qd(&self, data: &Data, contact: usize, qd: &[f64]) -> Vector2<f64> {
        let c = &self.contacts[contact];
        self.point_jdot_qd(data, c.link, c.position, qd)
    }

    /// Ground-frame centre of mass of `link`, after [`Model::kinematics`].
    pub fn link_com(&self, data: &Data, link: usize) -> Vector2<f64> {
        self.point_position(data, link, self.com[link])
    }

    /// Whole-body centre of mass, after [`Model::kinematics`].
    pub fn com(&self, data: &Data) -> Vector2<f64> {
        let sum = (0..self.link_count()).fold(Vector2::zeros(), |acc, k| {
            acc + self.link_com(data, k) * self.mass[k]
        });
        sum / self.total_mass()
    }

    /// Potential energy `g sum_k m_k z_k` (zero at `z = 0`), after [`Model::kinematics`].
    pub fn potential_energy(&self, data: &Data) -> f64 {
        (0..self.link_count())
            .map(|k| self.gravity * self.mass[k] * self.link_com(data, k).y)
            .sum()
    }

    /// Kinetic energy `sum_k v_k^T I_k v_k / 2` of the spatial velocities at `(q, qd)`.
    pub fn kinetic_energy(&self, data: &mut Data, q: &[f64], qd: &[f64]) -> f64 {
        self.kinematics(data, q);
        self.forward_pass(data, Some(qd), None);
        self.order
            .iter()
            .map(|&k| 0.5 * data.velocity[k].dot(&(data.body_inertia[k] * data.velocity[k])))
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cross_products_are_dual() {
        // v ×* f = -(v ×)^T f: <v × m, f> = -<m, v ×* f>.
        let v = Vector3::new(0.3, -1.2, 0.7);
        let m = Vector3::new(-0.4, 0.9, 2.1);
        let f = Vector3::new(1.1, 0.2, -0.5);
        let lhs = cross_motion(&v, &m).dot(&f);
        let rhs = -m.dot(&cross_force(&v, &f));
        assert!((lhs - rhs).abs() < 1e-15, "{lhs} vs {rhs}");
    }
}
