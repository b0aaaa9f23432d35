//! The merge of shard folders into one sweep: every shard of the same inputs, grid and split,
//! none missing, each complete; the points then refined as the unsharded sweep refines them.

use std::collections::{BTreeSet, HashSet};
use std::path::Path;

use crate::error::SweepError;
use crate::log::{keep_in, sort_points, SweepLog, LOG_FILE};
use crate::sweep::{difference, Provenance, Shard, SweepPoint};

/// One shard as read from its folder.
#[derive(Debug, Clone, PartialEq)]
pub struct ShardLog {
    /// The folder, for messages.
    pub name: String,
    /// What its points were computed from.
    pub provenance: Provenance,
    /// Its complete point records.
    pub points: Vec<SweepPoint>,
}

impl ShardLog {
    /// The shard in folder `dir` (its [`LOG_FILE`]); refused without a provenance record or
    /// with one that names no valid slice.
    pub fn read(dir: &Path) -> Result<ShardLog, SweepError> {
        ShardLog::from_log(dir, SweepLog::read(&dir.join(LOG_FILE))?)
    }

    /// The shard of folder `dir` from its log `log`, checked as [`ShardLog::read`] checks it.
    pub fn from_log(dir: &Path, log: SweepLog) -> Result<ShardLog, SweepError> {
        let path = dir.join(LOG_FILE);
        let provenance = log.provenance_of(&path)?.clone();
        if !provenance.shard.is_valid() {
            return Err(SweepError::InvalidShard {
                path,
                shard: provenance.shard,
            });
        }
        Ok(ShardLog {
            name: dir.display().to_string(),
            provenance,
            points: log.points,
        })
    }
}

/// Check that every shard has the inputs, grid and shard count of the first, that no shard
/// is missing, and that each holds all its points.
pub fn check_shards(shards: &[ShardLog]) -> Result<(), SweepError> {
    let first = shards.first().ok_or(SweepError::NoShards)?;
    for s in &shards[1..] {
        same_sweep(first, s)?;
    }
    let p0 = &first.provenance;
    let present: BTreeSet<usize> = shards.iter().map(|s| s.provenance.shard.index).collect();
    let missing: Vec<String> = (1..=p0.shard.count)
        .filter(|k| !present.contains(k))
        .map(|k| format!("{k}/{}", p0.shard.count))
        .collect();
    if !missing.is_empty() {
        return Err(SweepError::MissingShards { missing });
    }
    shards.iter().try_for_each(complete)
}

/// Whether `s` has the inputs, grid and split of `first`.
fn same_sweep(first: &ShardLog, s: &ShardLog) -> Result<(), SweepError> {
    let (p0, p) = (&first.provenance, &s.provenance);
    if let Some(difference) = p0.inputs.difference(&p.inputs) {
        return Err(SweepError::OtherInputs {
            difference,
            first: first.name.clone(),
            second: s.name.clone(),
        });
    }
    if let Some(difference) = difference(&p0.grid, &p.grid) {
        return Err(SweepError::OtherGrid {
            difference,
            first: first.name.clone(),
            second: s.name.clone(),
        });
    }
    if p.shard.count != p0.shard.count {
        return Err(SweepError::OtherSplit {
            first: first.name.clone(),
            first_shard: p0.shard,
            second: s.name.clone(),
            second_shard: p.shard,
        });
    }
    Ok(())
}

/// Whether `s` holds every point of its slice.
fn complete(s: &ShardLog) -> Result<(), SweepError> {
    let want = s.provenance.shard.points(&s.provenance.grid);
    let held: HashSet<[u64; 3]> = s.points.iter().map(|p| p.grid_point().key()).collect();
    let lacking = want.iter().filter(|q| !held.contains(&q.key())).count();
    if lacking > 0 {
        return Err(SweepError::IncompleteShard {
            name: s.name.clone(),
            shard: s.provenance.shard,
            lacking,
            total: want.len(),
        });
    }
    Ok(())
}

/// Shards combined into one sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct Merged {
    /// The provenance of the whole sweep (the shards' own, as slice 1 of 1).
    pub provenance: Provenance,
    /// Each point of the grid once, in the grid's order.
    pub points: Vec<SweepPoint>,
}

/// The shards combined, after [`check_shards`].
pub fn merge_shards(shards: Vec<ShardLog>) -> Result<Merged, SweepError> {
    check_shards(&shards)?;
    let mut provenance = shards
        .first()
        .ok_or(SweepError::NoShards)?
        .provenance
        .clone();
    provenance.shard = Shard::WHOLE;
    let all: Vec<SweepPoint> = shards.into_iter().flat_map(|s| s.points).collect();
    let mut points = keep_in(all, &provenance.grid.points());
    sort_points(&mut points);
    Ok(Merged { provenance, points })
}
