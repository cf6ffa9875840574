#!/bin/bash
# A Slurm job array that renders one dataset: each array task renders its
# own shard of the frames (--shard auto reads SLURM_ARRAY_TASK_ID and the
# array's size), all into one shared folder. Run it from the repository:
#
#     examples/slurm/office-array.sbatch
#     sdgc-merge -n 100000 /shared/datasets/office     # when all tasks are done
#
# Run as a command, it makes logs/, where the tasks' output goes (Slurm
# opens a task's --output file before the task starts, and fails the task
# when the folder is missing), then submits itself with sbatch; sbatch
# options given to it go first (--array=0-9 overrides the line below).
# `mkdir -p logs && sbatch examples/slurm/office-array.sbatch` is the same.
#
# How many tasks: frames per task = frames / tasks. Pick tasks so that each
# runs long enough to amortise start-up (scene compile and asset build take
# well under a second; a task of a few hundred frames is plenty) and short
# enough that a lost task costs little: sdgc-merge prints the command, with
# --resume, that renders whatever a failed task left undone. Here: 100 000
# frames / 200 tasks = 500 frames per task, at a few seconds per frame on 8
# cores, about 40 minutes per task.
#SBATCH --job-name=sdgc-office
#SBATCH --array=0-199
#SBATCH --cpus-per-task=8
#SBATCH --output=logs/sdgc-%A_%a.out

set -eu
if [ -z "${SLURM_JOB_ID:-}" ]; then
	mkdir -p logs
	exec sbatch "$@" "$0"
fi
# --resume: a task that is requeued or run again keeps the frames it
# finished and renders the rest; on a first run it simply starts.
exec build/sdgc examples/office/scene.yaml -n 100000 --seed 0 --shard auto \
	-j "${SLURM_CPUS_PER_TASK:-0}" -o /shared/datasets/office --resume
