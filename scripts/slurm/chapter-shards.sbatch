#!/usr/bin/env bash
# A chapter (ch4, ch7) as a Slurm array: one shard per array task, then the merge.
#
#   sbatch --array=1-16 scripts/slurm/chapter-shards.sbatch ch7 results/ch7 [reproduce options ...]
#   # when every task has finished (or: --dependency=afterok:<array job id>):
#   sbatch scripts/slurm/chapter-shards.sbatch --merge results/ch7
#
# The array's own numbering (--array=0-15 or 1-16) gives the shard:
# i = SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN + 1 of n = SLURM_ARRAY_TASK_COUNT.
# Every task writes OUT.shards/i and resumes there if it is requeued; the
# merge needs all n and refuses shards of another run or build.
# MIDSIZE_DRY_RUN=1 prints the command instead of running it (the test suite
# checks the arithmetic that way). Run it from the midsize checkout.
#SBATCH --job-name=midsize-chapter
#SBATCH --cpus-per-task=2
#SBATCH --time=01:00:00
set -euo pipefail
learn=${MIDSIZE_LEARN:-build/bin/midsize-learn}
run() {
  if [ -n "${MIDSIZE_DRY_RUN:-}" ]; then echo "$@"; else "$@"; fi
}
if [ "${1:-}" = "--merge" ]; then
  out=${2:?the output directory}
  dirs=()
  for d in "$out".shards/*/; do dirs+=("${d%/}"); done
  run "$learn" merge --out "$out" "${dirs[@]}"
  exit
fi
chapter=${1:?the chapter: ch4 or ch7}
out=${2:?the output directory}
shift 2
case "$chapter" in ch4|ch7) ;; *) echo "chapter-shards: the chapter is ch4 or ch7, not '$chapter'" >&2; exit 2;; esac
: "${SLURM_ARRAY_TASK_ID:?run as an array job: sbatch --array=1-N}"
i=$((SLURM_ARRAY_TASK_ID - ${SLURM_ARRAY_TASK_MIN:-1} + 1))
n=${SLURM_ARRAY_TASK_COUNT:?an array job sets SLURM_ARRAY_TASK_COUNT}
run "$learn" reproduce "$chapter" --shard "$i/$n" --jobs "${SLURM_CPUS_PER_TASK:-1}" --out "$out.shards/$i" "$@"
