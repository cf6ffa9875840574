#!/usr/bin/env bash
# test_slurm.sh: one dataset rendered by a real Slurm job array is byte for
# byte the dataset of one process.
#
# Starts a single-node Slurm on the loopback (scripts/slurm-local: Debian's
# slurmctld, slurmd and munged, configured in a temporary folder), submits
# `sbatch --array=0-3` whose tasks each render their shard (--shard auto)
# of a 40-frame dataset into one shared folder, merges the shards with
# sdgc-merge, and compares every file and the merged manifest with a single
# `sdgc -n 40` run; then the same for an array with a step,
# `--array=0-10:5`. Each task of the first runs the command line of the Kubernetes
# example (read back as an indexed Job by k8s_command), with only the scene,
# frame count, output folder and thread count replaced. Last, the Slurm
# example itself, run as its comment says, with only its program, scene,
# size and folder replaced.
# Skipped (exit 77) only where Slurm cannot be installed.
set -euo pipefail

root=${SDGC_SOURCE_ROOT:?}
sdgc=${SDGC:?}
merge=${SDGC_MERGE:?}
slurm_local=$root/scripts/slurm-local

if ! "$slurm_local" install >/dev/null 2>&1; then
	echo "SKIP: the Slurm packages (slurmctld slurmd slurm-client munge) cannot be installed here"
	exit 77
fi

work=$(mktemp -d /tmp/sdgc-slurm-XXXXXX)
cleanup() { "$slurm_local" stop "$work/slurm" || true; rm -rf "$work"; }
trap cleanup EXIT

# Ports of our own, so a Slurm already running on the machine is left alone.
export SDGC_SLURMCTLD_PORT=${SDGC_SLURMCTLD_PORT:-16817} SDGC_SLURMD_PORT=${SDGC_SLURMD_PORT:-16818}
mkdir -p "$work/slurm"
"$slurm_local" start "$work/slurm"
export SLURM_CONF=$work/slurm/slurm.conf

# The office example, small.
sed -e 's/resolution: \[512, 512\]/resolution: [64, 64]/' -e 's/subframes: 25/subframes: 2/' \
	"$root/examples/office/scene.yaml" > "$work/office.yaml"
grep -q 'resolution: \[64, 64\]' "$work/office.yaml"

# The Kubernetes example's command, adapted: the same flags, our values.
mapfile -t args < <("${SDGC_K8S_COMMAND:?}" "$root/examples/kubernetes/office-indexed-job.yaml")
[ "${args[0]}" = sdgc ] || { echo "FAIL: the example's command is not sdgc"; exit 1; }
command=("$sdgc" "$work/office.yaml")
for ((i = 2; i < ${#args[@]}; i++)); do
	case "${args[i]}" in
	-n) command+=(-n 40); i=$((i + 1)) ;;
	-o) command+=(-o "$work/sharded"); i=$((i + 1)) ;;
	-j) command+=(-j 1); i=$((i + 1)) ;;
	--shards) command+=(--shards 4); i=$((i + 1)) ;;
	*) command+=("${args[i]}") ;;
	esac
done
printf '%s\n' "${command[*]}" | grep -q -- '--shard auto' || { echo "FAIL: no --shard auto"; exit 1; }
{ echo '#!/bin/sh'; printf 'exec'; printf " '%s'" "${command[@]}"; echo; } > "$work/task.sh"
chmod +x "$work/task.sh"
echo "each task runs: ${command[*]}"

job=$(sbatch --parsable --array=0-3 --cpus-per-task=1 -o "$work/task-%a.log" "$work/task.sh")
echo "submitted job array $job"
# Poll squeue rather than sbatch --wait, whose own polling backs off to 42 s.
for _ in $(seq 1 600); do
	[ -z "$(squeue -h -j "$job" 2>/dev/null)" ] && break
	sleep 0.5
done
[ -z "$(squeue -h -j "$job" 2>/dev/null)" ] || { echo "FAIL: job $job did not finish"; exit 1; }
completed=$(grep "ArrayJobId=$job " "$work/slurm/jobcomp.txt" | grep "JobState=COMPLETED" | grep -c " ExitCode=0:0" || true)
if [ "$completed" -ne 4 ]; then
	echo "FAIL: $completed of 4 array tasks completed"
	cat "$work/slurm/jobcomp.txt" "$work"/task-*.log
	exit 1
fi
ls "$work/sharded"/frames.shard-0000[0-3]-of-00004.jsonl

"$merge" -n 40 "$work/sharded"
"$sdgc" "$work/office.yaml" -n 40 --seed 0 -o "$work/single" > /dev/null

# Every file of the single run is in the sharded folder with the same bytes;
# the sharded folder has nothing else but the shards' own manifests.
diff -r "$work/single" "$work/sharded" -x 'frames.shard-*' 
frames=$(find "$work/single" -name '*.png' -o -name '*.exr' | wc -l)
[ "$frames" -eq 160 ] || { echo "FAIL: expected 160 image files, found $frames"; exit 1; }

# An array with a step, --array=0-10:5: its three tasks (0, 5, 10) are the
# shards 0, 1 and 2 of 3, and together they render every frame.
step_job=$(sbatch --parsable --array=0-10:5 --cpus-per-task=1 -o "$work/step-%a.log" \
	--wrap "'$sdgc' '$work/office.yaml' -n 12 -j 1 --shard auto -o '$work/stepped'")
for _ in $(seq 1 600); do
	[ -z "$(squeue -h -j "$step_job" 2>/dev/null)" ] && break
	sleep 0.5
done
ls "$work/stepped"/frames.shard-0000[0-2]-of-00003.jsonl || { cat "$work"/step-*.log; exit 1; }
"$merge" -n 12 "$work/stepped" || { echo "FAIL: the stepped array left frames unrendered"; exit 1; }
"$sdgc" "$work/office.yaml" -n 12 --seed 0 -o "$work/single12" > /dev/null
diff -r "$work/single12" "$work/stepped" -x 'frames.shard-*'
# The Slurm example as written, but for its program, scene, size and
# folder: run as a command from a folder with no logs/, it makes logs/ and
# submits itself, and each task's output lands there.
example=$root/examples/slurm/office-array.sbatch
mkdir "$work/submit"
sed -e "s|build/sdgc|'$sdgc'|" -e "s|examples/office/scene.yaml|'$work/office.yaml'|" \
	-e 's|-n 100000|-n 6|' -e "s|/shared/datasets/office|'$work/example'|" \
	-e 's|--array=0-199|--array=0-1|' -e 's|--cpus-per-task=8|--cpus-per-task=1|' \
	"$example" > "$work/submit/office-array.sbatch"
for changed in "$sdgc" "$work/office.yaml" '-n 6' "$work/example" '--array=0-1' '--cpus-per-task=1'; do
	grep -q -F -- "$changed" "$work/submit/office-array.sbatch" ||
		{ echo "FAIL: the Slurm example no longer has what the test replaces by $changed"; exit 1; }
done
chmod +x "$work/submit/office-array.sbatch"
submitted=$(cd "$work/submit" && ./office-array.sbatch)
example_job=${submitted##* }
echo "the Slurm example: $submitted"
for _ in $(seq 1 600); do
	[ -z "$(squeue -h -j "$example_job" 2>/dev/null)" ] && break
	sleep 0.5
done
for task in 0 1; do
	[ -s "$work/submit/logs/sdgc-${example_job}_$task.out" ] ||
		{ echo "FAIL: no logs/sdgc-${example_job}_$task.out from the Slurm example"; ls -R "$work/submit"; exit 1; }
done
"$merge" -n 6 "$work/example" || { cat "$work/submit/logs/"*; exit 1; }
"$sdgc" "$work/office.yaml" -n 6 --seed 0 -o "$work/single6" > /dev/null
diff -r "$work/single6" "$work/example" -x 'frames.shard-*'

echo "PASS: 4 Slurm array tasks == one run (40 frames, $frames files, frames.jsonl identical);" \
	"an array of step 5 == one run (12 frames); the Slurm example makes its logs/ and == one run (6 frames)"
