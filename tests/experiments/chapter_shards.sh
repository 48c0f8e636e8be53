#!/usr/bin/env bash
# Chapters 7 and 4 in two shards with GNU parallel (scripts/chapter-parallel)
# equal the run in one go, file for file; the Slurm array script's shard
# arithmetic, by its dry run, gives every shard once for 0- and 1-based arrays.
#   chapter_shards.sh MIDSIZE_LEARN SOURCE_DIR WORK_DIR
set -euo pipefail
learn=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
opts=(--teams mixed --configurations 4 --dynamic-s 20 --fig-7-12-cell-s 5 --fig-7-12-seeds 1 --no-plots --seed 5)
MIDSIZE_LEARN=$learn "$src/scripts/chapter-parallel" ch7 2 2 "$work/merged" "${opts[@]}" > "$work/parallel.log" 2>&1 ||
  { cat "$work/parallel.log"; exit 1; }
"$learn" reproduce ch7 --jobs 2 --out "$work/whole" "${opts[@]}" > "$work/whole.log" 2>&1 || { cat "$work/whole.log"; exit 1; }
compared=0
for f in "$work/whole"/*; do
  name=$(basename "$f")
  case $name in run.json|units.jsonl) continue ;; esac
  cmp "$f" "$work/merged/$name" || { echo "ch7_shards: $name differs between the merged shards and the whole run"; exit 1; }
  compared=$((compared + 1))
done
[ "$compared" -gt 10 ] || { echo "ch7_shards: only $compared result files"; exit 1; }
# a finished shard is not run again: the second time nothing is computed
MIDSIZE_LEARN=$learn "$src/scripts/chapter-parallel" ch7 2 2 "$work/merged" "${opts[@]}" > "$work/again.log" 2>&1
if grep -q "units computed" "$work/again.log"; then echo "ch7_shards: a finished shard ran again"; exit 1; fi
# Chapter 4 the same way (its units are seven: the rows, Fig. 4.6, Table 4.4)
opts4=(--seed 5 --episodes 40 --collision-runs 40 --collision-model-runs 40 --repeat-pairs 10 --curve-seeds 1 --curve-episodes 20 40
       --approach-min-examples 4 --no-plots)
MIDSIZE_LEARN=$learn "$src/scripts/chapter-parallel" ch4 2 2 "$work/merged4" "${opts4[@]}" > "$work/parallel4.log" 2>&1 ||
  { cat "$work/parallel4.log"; exit 1; }
"$learn" reproduce ch4 --jobs 2 --out "$work/whole4" "${opts4[@]}" > "$work/whole4.log" 2>&1 || { cat "$work/whole4.log"; exit 1; }
compared4=0
while IFS= read -r f; do
  name=${f#"$work/whole4/"}
  case $name in run.json|units.jsonl) continue ;; esac
  cmp "$f" "$work/merged4/$name" || { echo "ch4_shards: $name differs between the merged shards and the whole run"; exit 1; }
  compared4=$((compared4 + 1))
done < <(find "$work/whole4" -type f)
[ "$compared4" -gt 20 ] || { echo "ch4_shards: only $compared4 result files"; exit 1; }
"$src/scripts/chapter-parallel" ch5 2 2 "$work/nope" > "$work/nope.log" 2>&1 && { echo "chapter-parallel took ch5"; exit 1; }
grep -q "the chapter is ch4 or ch7, not 'ch5'" "$work/nope.log" || { cat "$work/nope.log"; exit 1; }
# the Slurm script's shards: every one of 1..n once, whatever the array's first index
for min in 0 1; do
  seen=""
  for id in $(seq "$min" $((min + 2))); do
    line=$(cd "$src" && MIDSIZE_DRY_RUN=1 SLURM_ARRAY_TASK_ID=$id SLURM_ARRAY_TASK_MIN=$min SLURM_ARRAY_TASK_COUNT=3 \
      MIDSIZE_LEARN=$learn bash scripts/slurm/chapter-shards.sbatch ch7 "$work/slurm" --teams mixed)
    shard=$(echo "$line" | sed -n 's/.*--shard \([0-9]*\/[0-9]*\).*/\1/p')
    seen="$seen $shard"
    echo "$line" | grep -q -- "reproduce ch7 --shard $shard --jobs 1 --out $work/slurm.shards/${shard%/*} --teams mixed" ||
      { echo "ch7_shards: $line"; exit 1; }
  done
  [ "$seen" = " 1/3 2/3 3/3" ] || { echo "ch7_shards: array from $min gave shards$seen"; exit 1; }
done
merge=$(cd "$src" && MIDSIZE_DRY_RUN=1 MIDSIZE_LEARN=$learn bash scripts/slurm/chapter-shards.sbatch --merge "$work/merged")
[ "$merge" = "$learn merge --out $work/merged $work/merged.shards/1 $work/merged.shards/2" ] ||
  { echo "ch7_shards: the Slurm merge is '$merge'"; exit 1; }
echo "chapter_shards: ch7 $compared and ch4 $compared4 result files equal; Slurm shards 1/3 2/3 3/3"
