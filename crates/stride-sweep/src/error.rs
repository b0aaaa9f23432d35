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
