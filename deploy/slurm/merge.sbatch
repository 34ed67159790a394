#!/bin/bash
# spancheck on a Slurm cluster, step 2 of 2: merge the shards' partial files.
#
#   sbatch --dependency=afterok:ARRAY_JOB_ID merge.sbatch SPANCHECK PARTS_DIR RESULTS_DIR [MERGE_OPTION...]
#
# Runs `SPANCHECK merge PARTS_DIR --out RESULTS_DIR` in the submit directory (or --chdir), the
# directory the shards ran in: merge re-hashes the inventory and rule tables at the paths the
# shards recorded, relative to it (or pass --inventory FILE / --codes DIR). MERGE_OPTIONs:
# --format json,html,pdf, --inventory, --codes. `submit` beside this file submits it after the
# array with --dependency=afterok, so it runs once every shard task has succeeded.
#
# Merge refuses (exit 2, naming the file) a missing, duplicated, truncated, stale or
# mismatched partial file; see docs/scale-out.md, "What merge checks".
#
# The job's exit code is merge's, which is the unsharded assess's: 0 every bridge passes at its
# proposed speed, 1 at least one fails (Slurm shows the job FAILED, ExitCode 1:0; the results
# are complete, read RESULTS_DIR/results.json), 2 refused or bad usage, 3 internal error.
#
# What to adapt to your cluster (command-line options of sbatch override these lines):
#   --partition / --account  your site's.
#   --mem                    merge holds every result in memory and writes results.json in
#                            one piece: roughly 2-3 times the sum of the partial files
#                            (docs/scale-out.md, "Memory").
#   --time                   measured for the 14 bridges of the CI test (63 runs): 0.14 s with
#                            --format json, 1.9 s of CPU with json,html (the HTML report's
#                            figures); it grows with the number of bridges and runs.
#
#SBATCH --job-name=spancheck-merge
#SBATCH --cpus-per-task=1
#SBATCH --mem=8G
#SBATCH --time=00:30:00
#SBATCH --output=spancheck-merge-%j.log
##SBATCH --partition=PARTITION
##SBATCH --account=ACCOUNT
set -euo pipefail

if [ "$#" -lt 3 ]; then
    echo "usage: sbatch $0 SPANCHECK PARTS_DIR RESULTS_DIR [MERGE_OPTION...]" >&2
    exit 2
fi
spancheck=$1
parts=$2
results=$3
shift 3

echo "spancheck merge: job ${SLURM_JOB_ID:-?} on $(hostname) in $PWD, $("$spancheck" --version)" >&2

rc=0
"$spancheck" merge "$parts" --out "$results" "$@" || rc=$?
case "$rc" in
    0) echo "spancheck merge: every bridge passes; results in $results" >&2 ;;
    1) echo "spancheck merge: at least one bridge fails its check; results in $results" >&2 ;;
    2) echo "spancheck merge: refused (see the message above); re-run the shard it names" \
        "(deploy/slurm/submit --shards K ...) or remove the stale file, then merge again" >&2 ;;
    *) echo "spancheck merge: internal error (exit $rc)" >&2 ;;
esac
exit "$rc"
