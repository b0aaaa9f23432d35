//! Working buffers of the region constructions, kept per thread and reused, so that building
//! a region allocates nothing but the region's own vertex list (one region per path sample,
//! thousands per solve).

use std::cell::RefCell;

use crate::echelon::EchelonBuffers;
use crate::elimination::{RowFamily, TBound};
use crate::region::{ClipBuffers, HalfPlane};

/// Every buffer of one region construction; contents are scratch between uses.
#[derive(Debug, Default)]
pub(crate) struct Workspace {
    /// Half-planes of the region being built.
    pub(crate) half_planes: Vec<HalfPlane>,
    /// Bounds on the null-space coordinate (Fourier-Motzkin).
    pub(crate) bounds: Vec<TBound>,
    /// The rows of the solution family.
    pub(crate) rows: Vec<RowFamily>,
    /// The Gaussian elimination of the parallel form.
    pub(crate) echelon: EchelonBuffers,
    /// The polygon being clipped.
    pub(crate) clip: ClipBuffers,
}

thread_local! {
    static WORKSPACE: RefCell<Workspace> = RefCell::new(Workspace::default());
}

/// Run `f` with this thread's workspace. The constructions never call back into user code
/// while it is borrowed, so it is always free; should `f` ever re-enter, it gets a fresh
/// workspace instead (correct, only slower).
pub(crate) fn with_workspace<R>(f: impl FnOnce(&mut Workspace) -> R) -> R {
    WORKSPACE.with(|cell| match cell.try_borrow_mut() {
        Ok(mut workspace) => f(&mut workspace),
        Err(_) => f(&mut Workspace::default()),
    })
}
