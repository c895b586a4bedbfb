#!/usr/bin/env bash
# End-to-end test of `strata study --slurm` against a real single-node Slurm cluster started
# here: installs Debian's slurm-wlm and munge (skips, exit 0, only when they cannot be
# installed), starts munged, slurmctld and slurmd on this host with a minimal configuration in a
# temporary folder (its own munge socket and Slurm ports, so a system installation is not
# touched), submits tests/slurm/tiny.rhai as a job array, waits for it, gathers, and checks that
# study.csv has every run completed with the same metrics as the same study run locally
# (`strata study`), and that submitting again skips the completed runs.
#
#   tests/slurm/run.sh [STRATA_BINARY]     (default: target/debug/strata, built if missing)
#
# Needs root (daemons, apt). Takes about a minute after the packages are installed.
set -euo pipefail
cd "$(dirname "$0")/../.."
ROOT=$(pwd)
STRATA=${1:-${CARGO_TARGET_DIR:-$ROOT/target}/debug/strata}
[ -x "$STRATA" ] || cargo build --locked -p strata-cli
STRATA=$(realpath "$STRATA")

if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
  if ! { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends slurm-wlm munge >/dev/null; }; then
    echo "SKIP tests/slurm/run.sh: Debian's slurm-wlm and munge cannot be installed here (apt-get failed)"
    exit 0
  fi
fi

D=$(mktemp -d /tmp/strata-slurm.XXXXXX)
chmod 755 "$D"
PIDS=()
cleanup() {
  local status=$?
  echo "== stopping the daemons (${SECONDS} s)"
  if [ -n "${JOB:-}" ]; then scancel "$JOB" 2>/dev/null || true; fi
  scontrol shutdown >/dev/null 2>&1 || true
  for pid in "${PIDS[@]}"; do kill "$pid" 2>/dev/null || true; done
  # the daemons take a moment to stop; wait for them (then SIGKILL) so none outlives the test
  for pid in "${PIDS[@]}"; do
    for _ in $(seq 100); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null || true
  done
  if [ $status -ne 0 ]; then
    echo "--- failed; logs in $D:"
    tail -n 20 "$D"/*.log "$D"/out/slurm/logs/* 2>/dev/null || true
  else
    rm -rf "$D"
  fi
}
trap cleanup EXIT

# munge: a key of our own and a socket of our own
# (munged wants its key private and its socket's folder open to all)
mkdir -p "$D/munge" "$D/munge-run"
dd if=/dev/urandom of="$D/munge/munge.key" bs=1024 count=1 status=none
chown -R munge:munge "$D/munge" "$D/munge-run"
chmod 700 "$D/munge"
chmod 755 "$D/munge-run"
chmod 400 "$D/munge/munge.key"
runuser -u munge -- munged --key-file="$D/munge/munge.key" --socket="$D/munge-run/munge.sock" \
  --pid-file="$D/munge-run/munged.pid" --log-file="$D/munge/munged.log" --seed-file="$D/munge/munged.seed"
for _ in $(seq 50); do [ -f "$D/munge-run/munged.pid" ] && break; sleep 0.1; done
PIDS+=("$(cat "$D/munge-run/munged.pid")")

HOST=$(hostname -s)
NODE=$(slurmd -C | head -n 1)   # NodeName=HOST CPUs=... RealMemory=...
# Ports away from the defaults (6817/6818), in case a system Slurm runs here.
cat > "$D/slurm.conf" <<CONF
ClusterName=strata-test
SlurmctldHost=$HOST
SlurmctldPort=16817
SlurmdPort=16818
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$D/munge-run/munge.sock
StateSaveLocation=$D/state
SlurmdSpoolDir=$D/spool
SlurmctldPidFile=$D/slurmctld.pid
SlurmdPidFile=$D/slurmd.pid
SlurmctldLogFile=$D/slurmctld.log
SlurmdLogFile=$D/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
$NODE NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=test Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
CONF
mkdir -p "$D/state" "$D/spool"
export SLURM_CONF="$D/slurm.conf"
slurmctld -f "$SLURM_CONF"
slurmd -f "$SLURM_CONF"
for _ in $(seq 100); do
  [ -f "$D/slurmctld.pid" ] && [ -f "$D/slurmd.pid" ] && sinfo -h -o %T 2>/dev/null | grep -qx idle && break
  sleep 0.2
done
PIDS+=("$(cat "$D/slurmd.pid")" "$(cat "$D/slurmctld.pid")")
sinfo -h -o %T | grep -qx idle || { echo "FAIL: the node is not idle: $(sinfo 2>&1)"; exit 1; }
echo "== slurm up after ${SECONDS} s: $(sinfo -h -o '%P %D %T %c')"

STUDY=tests/slurm/tiny.rhai
echo "== strata study --slurm --submit"
"$STRATA" study "$STUDY" --out "$D/out" --slurm --submit --time 00:05:00 --cpus-per-task 1 2> "$D/submit.txt"
cat "$D/submit.txt"
JOB=$(sed -n 's/.*submitted job array \([0-9]*\) .*/\1/p' "$D/submit.txt")
[ -n "$JOB" ] || { echo "FAIL: no job id"; exit 1; }
for _ in $(seq 600); do
  [ -z "$(squeue -h -j "$JOB" 2>/dev/null)" ] && break
  sleep 0.5
done
[ -z "$(squeue -h -j "$JOB" 2>/dev/null)" ] || { echo "FAIL: job array $JOB still queued after 5 minutes"; squeue; exit 1; }

echo "== the array finished after ${SECONDS} s; strata study --gather"
"$STRATA" study "$STUDY" --out "$D/out" --gather
echo "== the same study run locally"
"$STRATA" study "$STUDY" --out "$D/local" --jobs 1

# Every run completed; the metric columns equal the local study's (all but wall_seconds).
python3 - "$D/out/study.csv" "$D/local/study.csv" <<'PY'
import csv, sys
slurm, local = (list(csv.DictReader(open(p))) for p in sys.argv[1:3])
assert [r["label"] for r in slurm] == [r["label"] for r in local], "labels differ"
for s, l in zip(slurm, local):
    assert s["status"] == "completed", f"{s['label']}: {s['status']} {s['error']}"
    for k in s:
        if k != "wall_seconds":
            assert s[k] == l[k], f"{s['label']}: {k} = {s[k]} on Slurm, {l[k]} locally"
print(f"study.csv: {len(slurm)} runs completed on Slurm, metrics equal to the local study's")
PY

echo "== resume: submitting again skips the completed runs"
"$STRATA" study "$STUDY" --out "$D/out" --slurm --submit 2>&1 | tee "$D/again.txt"
grep -q "all 2 runs completed before; nothing to submit" "$D/again.txt"
echo "slurm: 2 passed, 0 failed"
