//! One step of any planar tree robot as a producer of canonical constraints
//! (docs/own_robot.md): a [`Model`] from a robot description, a [`TreePath`] from a knot gait,
//! and the admissible region at any `s`.

use std::path::Path;

use serde::{Deserialize, Serialize};
use stride_dynamics::{Data, Description, Model};
use stride_gait::knots::KnotTable;
use stride_gait::tree_path::read_tree_gait;
use stride_gait::tree_rows::{lambda_names, row_kinds, tree_rows};
use stride_gait::{RowKind, TreeGait, TreePath, TreePoint, TreeRows};
use stride_phase::RegionField;
use stride_polygon::{FamilyView, Region, RegionBounds, SerialView, Side};

use crate::error::StepError;

/// A step of a tree robot: its constant model and its checked path.
#[derive(Debug, Clone)]
pub struct TreeStep {
    model: Model,
    path: TreePath,
    breakpoints: Vec<f64>,
}

impl TreeStep {
    /// The step of `path` for `model`.
    pub fn new(model: Model, path: TreePath) -> TreeStep {
        let breakpoints = path.knots();
        TreeStep {
            model,
            path,
            breakpoints,
        }
    }

    /// Read a robot description (either robot file format, docs/formats.md) and a knot gait
    /// naming its contact points, and assemble the step.
    ///
    /// Errors: the robot file's ([`stride_dynamics::ModelError`]) and the gait's
    /// ([`stride_gait::GaitError`], [`TreePath::read`]).
    pub fn read(robot: &Path, gait: &Path) -> Result<TreeStep, StepError> {
        TreeStepInputs::read(robot, gait)?.step()
    }

    /// The robot's model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The path.
    pub fn path(&self) -> &TreePath {
        &self.path
    }

    /// The phase whose constraints hold at `(s, side)`.
    pub fn phase(&self, s: f64, side: Side) -> usize {
        self.path.phase_index(s, side == Side::After)
    }

    /// The path point and its projected rows at `(s, side)`.
    pub fn rows(&self, s: f64, side: Side) -> Result<(TreePoint, TreeRows), StepError> {
        let point = self.path.point(s, self.phase(s, side))?;
        let mut data = Data::new(&self.model);
        let rows = tree_rows(&self.model, &mut data, &self.path, &point)?;
        Ok((point, rows))
    }

    /// The names of the contact points of `contacts`, in schedule order.
    pub fn contact_names(&self, contacts: &[stride_gait::Contact]) -> Vec<String> {
        let points = self.model.contacts();
        contacts
            .iter()
            .flat_map(|c| c.points())
            .map(|p| points[p].name.clone())
            .collect()
    }

    /// The names of the rows of `phase` ([`lambda_names`]), with the zero-dynamics row
    /// when it is `underactuated`.
    pub fn row_names(&self, phase: usize, underactuated: bool) -> Vec<String> {
        let contacts = &self.path.phases()[phase].contacts;
        lambda_names(&self.model, contacts, underactuated)
    }

    /// What each row of `phase` bounds ([`row_kinds`], from the actuators and the contacts),
    /// in the order of [`TreeStep::row_names`].
    pub fn row_kinds(&self, phase: usize, underactuated: bool) -> Vec<RowKind> {
        let contacts = &self.path.phases()[phase].contacts;
        row_kinds(&self.model, contacts, underactuated)
    }

    /// The projected rows at `point` of this step's path with the friction coefficient `mu`
    /// instead of the gait's ([`TreePath::with_mu`]).
    ///
    /// Errors: as [`TreeStep::rows`].
    pub fn rows_with_mu(&self, point: &TreePoint, mu: f64) -> Result<TreeRows, StepError> {
        let mut data = Data::new(&self.model);
        Ok(tree_rows(
            &self.model,
            &mut data,
            &self.path.with_mu(mu),
            point,
        )?)
    }

    /// The admissible region in the `(sddot, sdot^2)` plane at `(s, side)`, within `bounds`:
    /// the serial rows, or the solution family of a phase with a free internal force.
    pub fn region_within(
        &self,
        s: f64,
        side: Side,
        bounds: RegionBounds,
    ) -> Result<Region, StepError> {
        let (_, r) = self.rows(s, side)?;
        Ok(region_of_rows(&r, bounds)?)
    }
}

/// The inputs of a tree robot's step as read: the robot description, the knot gait and its
/// knots. `stride solve` writes them into the run folder (`inputs.json`) so that the step
/// can be rebuilt from the folder alone; every `f64` reads back exactly, so the step
/// rebuilt ([`TreeStepInputs::step`]) is the step solved.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TreeStepInputs {
    /// The robot file as read (either form, as a tree description).
    pub robot: Description,
    /// The knot gait file as read (its `path.knots` names the knot file it was read from).
    pub gait: TreeGait,
    /// The knot file's table as read.
    pub knots: KnotTable,
}

impl TreeStepInputs {
    /// Read a robot file (either form) and a knot gait naming its contact points with its
    /// knot file.
    ///
    /// Errors: the robot file's ([`stride_dynamics::ModelError`]) and the gait's
    /// ([`stride_gait::GaitError`], [`read_tree_gait`]).
    pub fn read(robot: &Path, gait: &Path) -> Result<TreeStepInputs, StepError> {
        let robot = Description::from_path(robot)?;
        let (gait, knots) = read_tree_gait(&Model::new(&robot)?, gait)?;
        Ok(TreeStepInputs { robot, gait, knots })
    }

    /// The step of these inputs: the robot's model (validated, [`Model::new`]) on the
    /// checked path.
    ///
    /// Errors: [`stride_dynamics::ModelError`] for an invalid description, those of
    /// [`TreePath::new`] for the gait and its knots.
    pub fn step(&self) -> Result<TreeStep, StepError> {
        let model = Model::new(&self.robot)?;
        let path = TreePath::new(&model, &self.gait, &self.knots)?;
        Ok(TreeStep::new(model, path))
    }
}

/// The admissible region of `rows` within `bounds`: their serial form, or the solution
/// family of a phase with a free internal force.
///
/// Errors: [`stride_polygon::PolygonError`] for malformed rows (lengths, non-finite values).
pub fn region_of_rows(
    r: &TreeRows,
    bounds: RegionBounds,
) -> Result<Region, stride_polygon::PolygonError> {
    match &r.null {
        None => SerialView {
            c: &r.c,
            d: &r.d,
            e: &r.e,
            lo: &r.lo,
            hi: &r.hi,
        }
        .region(bounds),
        Some(null) => {
            let particular: Vec<[f64; 3]> =
                (0..r.c.len()).map(|j| [r.e[j], r.c[j], r.d[j]]).collect();
            FamilyView {
                particular: &particular,
                null,
                lo: &r.lo,
                hi: &r.hi,
            }
            .region(bounds)
        }
    }
}

impl RegionField for TreeStep {
    type Error = StepError;

    fn region(&self, s: f64, side: Side, bounds: RegionBounds) -> Result<Region, StepError> {
        self.region_within(s, side, bounds)
    }

    fn breakpoints(&self) -> &[f64] {
        &self.breakpoints
    }
}
