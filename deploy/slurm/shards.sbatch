#!/bin/bash
# spancheck on a Slurm cluster, step 1 of 2: one array task per shard.
#
#   sbatch --array=1-N shards.sbatch SPANCHECK INVENTORY N PARTS_DIR [ASSESS_OPTION...]
#
# Task K runs `SPANCHECK assess INVENTORY --shard auto/N --out PARTS_DIR`; spancheck takes K
# from SLURM_ARRAY_TASK_ID, so the array must be 1-N (a single shard is re-run with
# --array=K). N is given literally, never as $SLURM_ARRAY_TASK_COUNT, which is 1 when one
# task is resubmitted. ASSESS_OPTIONs (--speeds, --tracks, --rule-sets, --no-refinement,
# --codes, --keep-going ...) go to every shard unchanged, and must be the same for all.
# `submit` beside this file submits the array and the dependent merge (merge.sbatch) together.
#
# The job runs in the submit directory (or --chdir): INVENTORY and the rule tables (`codes/`
# unless --codes) are read relative to it, and merge later looks for them at the same paths.
# That directory, PARTS_DIR and SPANCHECK must be on storage that every node sees at the same
# path (docs/scale-out.md, "Running it on your cluster").
#
# What to adapt to your cluster (command-line options of sbatch override these lines):
#   --partition / --account  your site's; uncomment the lines below or pass them to sbatch.
#   --cpus-per-task          threads per shard (spancheck --jobs follows it). Runs are
#                            independent, so more cores per shard and fewer shards are as good
#                            as the reverse while every shard has many more runs than threads.
#   --mem                    a shard holds its bridges' results: measured peak RSS 19 MB for
#                            a shard of 15 runs, 51 MB for 638 runs (the illustrative network's
#                            whole sweep in one shard), i.e. about 20 MB + 50 kB per run.
#   --time                   from the estimate every shard prints on stderr ("shard K/N: ...
#                            estimated S s on one thread") divided by the cores, plus margin
#                            (docs/scale-out.md, "Sizing a job").
#
#SBATCH --job-name=spancheck-shard
#SBATCH --cpus-per-task=4
#SBATCH --mem=4G
#SBATCH --time=01:30:00
#SBATCH --output=spancheck-shard-%A_%a.log
##SBATCH --partition=PARTITION
##SBATCH --account=ACCOUNT
set -euo pipefail

if [ "$#" -lt 4 ]; then
    echo "usage: sbatch --array=1-N $0 SPANCHECK INVENTORY N PARTS_DIR [ASSESS_OPTION...]" >&2
    exit 2
fi
spancheck=$1
inventory=$2
shards=$3
parts=$4
shift 4

if [ -z "${SLURM_ARRAY_TASK_ID:-}" ]; then
    echo "$0: SLURM_ARRAY_TASK_ID is not set: submit this script as a job array," \
        "sbatch --array=1-$shards ..." >&2
    exit 2
fi

echo "spancheck shard ${SLURM_ARRAY_TASK_ID}/${shards}: job ${SLURM_ARRAY_JOB_ID:-?}_${SLURM_ARRAY_TASK_ID}" \
    "on $(hostname) in $PWD, ${SLURM_CPUS_PER_TASK:-1} CPUs, $("$spancheck" --version)" >&2

mkdir -p "$parts"
partial="$parts/results.shard-${SLURM_ARRAY_TASK_ID}-of-${shards}.json"
keep_going=false
if [[ " $* " == *" --keep-going "* ]]; then
    keep_going=true
    rm -f "$partial" # so that below, its presence says this run wrote it
fi
# Run directly rather than through srun: one process per task, and srun of Slurm 22.05 does
# not inherit --cpus-per-task from the batch step.
rc=0
"$spancheck" assess "$inventory" --shard "auto/$shards" --out "$parts" \
    --jobs "${SLURM_CPUS_PER_TASK:-1}" --quiet "$@" || rc=$?

# 0: every bridge of this shard passes; 1: some fail. Both are results, and the task succeeded
# (so the merge's afterok dependency holds). 2: bad input or usage, 3: internal error: the task
# fails with that code, and the merge is not run. Under --keep-going, 2 can also mean "invalid
# bridges were set aside" with the partial file written: a result as well.
ok=false
case "$rc" in
    0 | 1) ok=true ;;
    2) if "$keep_going" && [ -f "$partial" ]; then ok=true; fi ;;
esac
if "$ok"; then
    echo "spancheck shard ${SLURM_ARRAY_TASK_ID}/${shards}: done (assess exit $rc)" >&2
    exit 0
fi
echo "spancheck shard ${SLURM_ARRAY_TASK_ID}/${shards}: FAILED (assess exit $rc); fix the cause" \
    "above, then re-run this shard alone (deploy/slurm/submit --shards ${SLURM_ARRAY_TASK_ID} ...)" >&2
exit "$rc"
