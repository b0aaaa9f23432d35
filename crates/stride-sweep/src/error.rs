//! Typed errors of the sweep driver: its files and the refusals of `resume` and `merge`.

use std::path::PathBuf;

use thiserror::Error;

use crate::sweep::{Difference, Shard};

/// An error reading a sweep's records or combining them.
#[derive(Debug, Error)]
pub enum SweepError {
    /// A file could not be read.
    #[error("cannot read {}", .path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// A record could not be written as JSON.
    #[error("cannot write a sweep record as JSON")]
    Json(#[from] serde_json::Error),
    /// A log without a provenance record: its inputs are unknown.
    #[error("{} has no provenance record (written by an older stride, or not a sweep log): its inputs are unknown", .path.display())]
    NoProvenance {
        /// The log.
        path: PathBuf,
    },
    /// A log's provenance names a slice that is not one.
    #[error("{}: the provenance record names shard {shard}, which is not a slice K/N with 1 <= K <= N", .path.display())]
    InvalidShard {
        /// The log.
        path: PathBuf,
        /// The slice it names.
        shard: Shard,
    },
    /// A slice written as text is not `K/N` with whole numbers `K` and `N`.
    #[error("must be K/N with whole numbers K and N, got {text:?}")]
    ShardSyntax {
        /// The text.
        text: String,
    },
    /// A slice `K/N` without `1 <= K <= N`.
    #[error("K/N needs 1 <= K <= N, got {shard}")]
    ShardRange {
        /// The slice.
        shard: Shard,
    },
    /// Points computed from other inputs.
    #[error("`{}` is {} in {first} and {} in {second}", .difference.key, .difference.recorded, .difference.given)]
    OtherInputs {
        /// The first key that differs.
        difference: Difference,
        /// Where the recorded value comes from (a log or a shard folder).
        first: String,
        /// Where the other value comes from.
        second: String,
    },
    /// Shards of different grids.
    #[error("the shards belong to different grids (--from, --to, --count, --s-c, --mu): `{}` is {} in {first} and {} in {second}", .difference.key, .difference.recorded, .difference.given)]
    OtherGrid {
        /// The first key that differs.
        difference: Difference,
        /// The first shard.
        first: String,
        /// The other shard.
        second: String,
    },
    /// Shards of different splits.
    #[error("the shards belong to different splits: {first} is shard {first_shard} and {second} is shard {second_shard}")]
    OtherSplit {
        /// The first shard folder.
        first: String,
        /// Its slice.
        first_shard: Shard,
        /// The other shard folder.
        second: String,
        /// Its slice.
        second_shard: Shard,
    },
    /// No shard to merge.
    #[error("merge needs at least one shard folder")]
    NoShards,
    /// Slices missing from a merge.
    #[error("shard {} missing: merge needs every shard", .missing.join(", "))]
    MissingShards {
        /// The slices missing, as `K/N`.
        missing: Vec<String>,
    },
    /// A shard without all its points.
    #[error("{name} (shard {shard}) lacks {lacking} of its {total} points: complete it with `stride sweep --resume --shard {shard}` and the same options")]
    IncompleteShard {
        /// The shard folder.
        name: String,
        /// Its slice.
        shard: Shard,
        /// How many of its points are missing.
        lacking: usize,
        /// How many it should hold.
        total: usize,
    },
}

/// An error in the request of an optimization (`stride optimize`): a varied key, its
/// bounds, or an option. Candidates that cannot be walked are never errors: they are the
/// constraints of the search.
#[derive(Debug, Error)]
pub enum OptimizeError {
    /// A `--vary` that is not `KEY=LO..HI`.
    #[error("--vary must be KEY=LO..HI (e.g. step_length=0.3..0.6), got {text:?}")]
    BoundSyntax {
        /// The text.
        text: String,
    },
    /// A key that cannot be varied.
    #[error("`{key}` cannot be varied: the keys are {} (mu is the ground's, not the gait's)", crate::optimize::Key::NAMES.join(", "))]
    UnknownKey {
        /// The key given.
        key: String,
    },
    /// A range that is not one: `LO` not below `HI`, or not finite.
    #[error("the range of `{key}` must have LO < HI, both finite, got {lo}..{hi}")]
    EmptyRange {
        /// The key.
        key: String,
        /// Its lower bound.
        lo: f64,
        /// Its upper bound.
        hi: f64,
    },
    /// A bound the gait file does not accept for its key.
    #[error("the bound {value} of `{key}` is not a valid gait value")]
    OutOfRange {
        /// The key.
        key: String,
        /// The bound.
        value: f64,
        /// Why the gait refuses it.
        #[source]
        source: stride_gait::GaitError,
    },
    /// A key varied twice, or `x_s` and `x_e` together (`x_e = 1 + x_s`, one key).
    #[error("`{key}` is varied twice (x_s and x_e are one key: x_e = 1 + x_s)")]
    Duplicate {
        /// The key.
        key: String,
    },
    /// Nothing to vary.
    #[error("at least one key must be varied")]
    NoKeys,
    /// An option out of its range.
    #[error("{option} must be {range}, got {value}")]
    Option {
        /// The option.
        option: &'static str,
        /// Its accepted range.
        range: &'static str,
        /// The value given.
        value: String,
    },
}
