#!/usr/bin/env bash
# A step-length x s_c x mu sweep as a Slurm job array: each task runs one shard, appending
# its points to its own folder; a final `stride merge` combines them.
#
#   cargo build --release -p stride-cli
#   sbatch docs/slurm_sweep.sh
#   target/release/stride merge results/shards/* --out results/sweep   # after the array
#
#SBATCH --job-name=stride-sweep
#SBATCH --array=1-16
#SBATCH --cpus-per-task=2
#SBATCH --time=00:10:00
set -euo pipefail
N=${SLURM_ARRAY_TASK_COUNT:-16}
K=${SLURM_ARRAY_TASK_ID:-1}
target/release/stride sweep \
  --robot data/robots/table2.json --gait data/gaits/example1.json \
  --from 0.30 --to 0.55 --count 51 --s-c 0.7,0.75,0.8,0.85 --mu 0.2,0.3 \
  --threads "${SLURM_CPUS_PER_TASK:-2}" --no-refine \
  --shard "$K/$N" --resume --out "results/shards/$K"
