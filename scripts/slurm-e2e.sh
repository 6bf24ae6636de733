#!/usr/bin/env bash
# The Slurm recipe of docs/experiment.md, run for real: installs Debian's slurm-wlm and
# munge, starts a one-node cluster on this machine, submits the recipe as an array of 4
# tasks, merges the slices with `sfsl merge`, and checks that the merged output is byte
# for byte what one machine's `--batch` writes. Then the sweep recipe: a Sobol design
# over the calibration space as an array of 4 slices (`sfsl sweep --cell-range`), merged
# by a job that waits for the array, compared with the unsliced sweep, and a calibration
# started from the merged sweep's best.toml. Needs root and apt-get: without them it
# fails under CI, naming what is missing, and skips visibly elsewhere; it stops the
# daemons it started on exit.
#
#   bash scripts/slurm-e2e.sh            # 40 runs in 4 slices of 10; a 24-point design
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
# shellcheck source=scripts/ci-lib.sh
. "$ROOT/scripts/ci-lib.sh"
T0=$SECONDS
RUNS=${RUNS:-40}
TASKS=4
PER=$((RUNS / TASKS))

[ "$(id -u)" = 0 ] || missing slurm-e2e "not root: root installs and starts slurm-wlm"
if ! command -v slurmctld >/dev/null 2>&1 || ! command -v munged >/dev/null 2>&1; then
  echo "slurm-e2e: installing slurm-wlm and munge"
  export DEBIAN_FRONTEND=noninteractive
  (apt-get update -qq && apt-get install -y -qq slurm-wlm munge >/dev/null) ||
    missing slurm-e2e "apt-get could not install slurm-wlm and munge"
fi

cargo build --release --quiet
# shellcheck source=scripts/target-dir.sh
. "$ROOT/scripts/target-dir.sh"
BIN=$(sfsl_target_dir)/release/sfsl
[ -x "$BIN" ] || { echo "slurm-e2e: no binary at $BIN"; exit 1; }

WORK=$(mktemp -d /tmp/sfsl-slurm.XXXXXX)
chmod 755 "$WORK"
PIDS=()
OWN_MUNGE=0
cleanup() {
  for p in "${PIDS[@]}"; do kill "$p" 2>/dev/null || true; done
  # runuser leaves munged behind; it is ours only when no munge answered before.
  if [ "$OWN_MUNGE" = 1 ]; then
    pkill -x munged 2>/dev/null || true
    for _ in $(seq 50); do pgrep -x munged >/dev/null || break; sleep 0.2; done
  fi
  sleep 1
  for p in "${PIDS[@]}"; do kill -9 "$p" 2>/dev/null || true; done
}
trap cleanup EXIT

# munge: a key of its own for this cluster, the daemon in the foreground.
mkdir -p /etc/munge /var/lib/munge /var/log/munge /run/munge
if [ ! -s /etc/munge/munge.key ]; then
  dd if=/dev/urandom bs=1 count=1024 of=/etc/munge/munge.key status=none
fi
chown -R munge:munge /etc/munge /var/lib/munge /var/log/munge /run/munge
chmod 700 /etc/munge
chmod 400 /etc/munge/munge.key
if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
  runuser -u munge -- /usr/sbin/munged --foreground >"$WORK/munged.log" 2>&1 &
  PIDS+=($!)
  OWN_MUNGE=1
  for _ in $(seq 50); do munge -n 2>/dev/null | unmunge >/dev/null 2>&1 && break; sleep 0.2; done
fi
munge -n | unmunge >/dev/null || { echo "slurm-e2e: munge does not start"; cat "$WORK/munged.log"; exit 1; }

# A one-node cluster: this host runs the controller and the compute daemon.
HOST=$(hostname -s)
CPUS=$(nproc)
mkdir -p /etc/slurm /var/spool/slurmctld /var/spool/slurmd /var/log/slurm
cat >/etc/slurm/slurm.conf <<EOF
ClusterName=sfsl-e2e
SlurmctldHost=$HOST
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
SlurmctldPidFile=/run/slurmctld.pid
SlurmdPidFile=/run/slurmd.pid
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
SlurmctldTimeout=30
SlurmdTimeout=30
NodeName=$HOST CPUs=$CPUS State=UNKNOWN
PartitionName=e2e Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
EOF
slurmctld -D -i >"$WORK/slurmctld.log" 2>&1 &
PIDS+=($!)
slurmd -D >"$WORK/slurmd.log" 2>&1 &
PIDS+=($!)
for _ in $(seq 100); do
  state=$(sinfo -h -n "$HOST" -o %T 2>/dev/null || true)
  case "$state" in idle*|mixed*|allocated*) break ;; esac
  sleep 0.3
done
if ! sinfo -h -n "$HOST" -o %T 2>/dev/null | grep -qE 'idle|mixed|allocated'; then
  echo "slurm-e2e: the node did not come up"
  tail -20 "$WORK/slurmctld.log" "$WORK/slurmd.log"
  exit 1
fi
echo "slurm-e2e: cluster up on $HOST ($CPUS CPUs) after $((SECONDS - T0)) s"

# The recipe of docs/experiment.md, as an array of $TASKS tasks of $PER runs each.
export SOURCE_DATE_EPOCH=1700000000
cat >"$WORK/array.sh" <<EOF
#!/bin/bash
#SBATCH --array=0-$((TASKS - 1)) --cpus-per-task=1 --time=00:10:00
#SBATCH --output=$WORK/task-%a.log
A=\$((SLURM_ARRAY_TASK_ID * $PER)); B=\$((A + $PER))
cd $ROOT
RAYON_NUM_THREADS=\$SLURM_CPUS_PER_TASK \\
  $BIN --batch --runs $RUNS --run-range \$A..\$B --out $WORK/slices/\$SLURM_ARRAY_TASK_ID
EOF
mkdir -p "$WORK/slices"
sbatch --wait --export=ALL "$WORK/array.sh" >"$WORK/sbatch.out" || {
  echo "slurm-e2e: the array job failed"
  cat "$WORK"/task-*.log "$WORK/sbatch.out" 2>/dev/null
  exit 1
}
echo "slurm-e2e: $(cat "$WORK/sbatch.out"): $TASKS tasks done after $((SECONDS - T0)) s"
for k in $(seq 0 $((TASKS - 1))); do
  [ -f "$WORK/slices/$k/results.json" ] || { echo "slurm-e2e: slice $k wrote nothing"; cat "$WORK/task-$k.log"; exit 1; }
done

"$BIN" merge "$WORK"/slices/* --out "$WORK/merged" >"$WORK/merged.txt"
"$BIN" --batch --runs "$RUNS" --out "$WORK/whole" >"$WORK/whole.txt"
if ! diff -r "$WORK/merged" "$WORK/whole" >"$WORK/diff.txt" || ! cmp -s "$WORK/merged.txt" "$WORK/whole.txt"; then
  echo "slurm-e2e: FAILED: the merged slices differ from one machine's run"
  head -40 "$WORK/diff.txt"
  diff "$WORK/merged.txt" "$WORK/whole.txt" | head -20
  exit 1
fi
files=$(find "$WORK/merged" -type f | wc -l)
echo "slurm-e2e: ok: $TASKS Slurm tasks merged are byte-identical to one machine's $RUNS runs ($files files and the table), in $((SECONDS - T0)) s"

# The sweep recipe of docs/experiment.md: a design over the calibration space, sliced.
CELLS=24
SPER=$(((CELLS + TASKS - 1) / TASKS))
SWEEP="sweep --space configs/calibration-space.toml --design $CELLS --methods fsl --runs 3"
# shellcheck disable=SC2086
"$BIN" $SWEEP --out "$WORK/sweep-whole" >"$WORK/sweep-whole.txt" 2>"$WORK/sweep-whole.err"
cat >"$WORK/sweep-array.sh" <<EOF
#!/bin/bash
#SBATCH --array=0-$((TASKS - 1)) --cpus-per-task=1 --time=00:10:00
#SBATCH --output=$WORK/sweep-task-%a.log
A=\$((SLURM_ARRAY_TASK_ID * $SPER)); B=\$((A + $SPER))
cd $ROOT
RAYON_NUM_THREADS=\$SLURM_CPUS_PER_TASK \\
  $BIN $SWEEP --cell-range \$A..\$B --out $WORK/sweep-slices/\$SLURM_ARRAY_TASK_ID
EOF
cat >"$WORK/sweep-merge.sh" <<EOF
#!/bin/bash
#SBATCH --output=$WORK/sweep-merge.log
cd $ROOT
$BIN merge $WORK/sweep-slices/* --out $WORK/sweep-merged >$WORK/sweep-merged.txt
$BIN calibrate --space configs/calibration-space.toml --config $WORK/sweep-merged/best.toml \\
  --budget 4 --runs 2 --noise-blocks 2 --finalists 1 --final-factor 1 --out $WORK/calibration
EOF
mkdir -p "$WORK/sweep-slices"
ARRAY=$(sbatch --parsable --export=ALL "$WORK/sweep-array.sh")
if ! sbatch --wait --dependency=afterok:"$ARRAY" --export=ALL "$WORK/sweep-merge.sh" >"$WORK/sbatch-merge.out"; then
  echo "slurm-e2e: the sweep's merge and calibration job failed"
  cat "$WORK"/sweep-task-*.log "$WORK/sweep-merge.log" 2>/dev/null
  exit 1
fi
if ! diff -r "$WORK/sweep-merged" "$WORK/sweep-whole" >"$WORK/sweep-diff.txt" \
  || ! cmp -s "$WORK/sweep-merged.txt" "$WORK/sweep-whole.txt"; then
  echo "slurm-e2e: FAILED: the merged sweep slices differ from the unsliced sweep"
  head -40 "$WORK/sweep-diff.txt"
  diff "$WORK/sweep-merged.txt" "$WORK/sweep-whole.txt" | head -20
  exit 1
fi
if [ ! -s "$WORK/calibration/paper-fsl.toml" ]; then
  echo "slurm-e2e: the calibration from the sweep's best.toml wrote nothing"
  cat "$WORK/sweep-merge.log"
  exit 1
fi
echo "slurm-e2e: ok: a design of $CELLS points in $TASKS Slurm tasks merged is byte-identical to the unsliced sweep (and its table); a calibration from its best.toml ran after the merge, in $((SECONDS - T0)) s"
rm -rf "$WORK"
