#!/usr/bin/env bash
# Issue 15: `telewalk campaign --slurm` through a real one-node Slurm cluster brought up here, in a
# fresh temp folder on free ports (as ../shared FACTS section 8 measured it: munged, slurmctld,
# slurmd, each in the foreground in the background, readiness polled with timeouts), a 4-job campaign
# on the rate axis (issue 30: 2 scenarios x 1 seed x 2 control rates, 100 and 500 Hz, of a 0.2 m walk,
# time-true "measured" timing, no bisection) submitted as a job array, its 4 results and the verdict per
# rate checked, and everything stopped in reverse order by the EXIT trap.
# Usage: campaign_slurm_test.sh BUILD/bin/telewalk SOURCE_DIR
set -euo pipefail
exe=$1
src=$2

fail() { echo "FAIL: $*" >&2; exit 1; }
# Missing Slurm is a failure that says so, never a silent pass (./setup.sh installs both packages).
for b in mungekey munged slurmctld slurmd sbatch squeue scontrol sinfo; do
  command -v "$b" > /dev/null || fail "'$b' not found: install the Debian packages slurm-wlm and munge (./setup.sh does)"
done
[ "$(id -u)" -eq 0 ] || fail "the one-node cluster runs its daemons as root (SlurmUser=root); run as root"

tmp=$(mktemp -d /tmp/telewalk_slurm_test.XXXXXX)
chmod 755 "$tmp"
mkdir -p "$tmp/munge" "$tmp/state" "$tmp/spool" "$tmp/log"
chmod 755 "$tmp/munge"
pids=()
teardown() {
  local rc=$?
  set +e
  # slurmd last started, first stopped; before it, let the job steps leave its spool folder.
  for _ in $(seq 100); do
    [ -n "$(find "$tmp/spool" -type s 2> /dev/null)" ] || break  # the steps' sockets (NODE_JOB.STEP)
    sleep 0.1
  done
  for ((i = ${#pids[@]} - 1; i >= 0; i--)); do
    kill -TERM "${pids[i]}" 2> /dev/null
    for _ in $(seq 100); do kill -0 "${pids[i]}" 2> /dev/null || break; sleep 0.1; done
    kill -KILL "${pids[i]}" 2> /dev/null
    wait "${pids[i]}" 2> /dev/null
  done
  if [ "$rc" -ne 0 ]; then
    for f in "$tmp"/log/*.log; do echo "---- $f"; tail -20 "$f"; done >&2
  fi
  rm -rf "$tmp"
  echo "torn down; $SECONDS s in all"
  exit "$rc"
}
trap teardown EXIT

# Polls `cmd` until its output matches `want`, at most `secs` seconds.
wait_for() {
  local secs=$1 want=$2; shift 2
  local t0=$SECONDS
  until "$@" 2> /dev/null | grep -q "$want"; do
    [ $((SECONDS - t0)) -lt "$secs" ] || fail "timed out after ${secs}s waiting for '$*' to say '$want'"
    sleep 0.1
  done
}

read -r ctl_port node_port < <(python3 -c '
import socket
s = [socket.socket() for _ in range(2)]
for x in s: x.bind(("127.0.0.1", 0))
print(*[x.getsockname()[1] for x in s])')

mungekey -c -k "$tmp/munge/munge.key"
chmod 600 "$tmp/munge/munge.key"
munged -F --key-file="$tmp/munge/munge.key" --socket="$tmp/munge/munge.socket" \
  --pid-file="$tmp/munge/munged.pid" --seed-file="$tmp/munge/munged.seed" --log-file="$tmp/log/munged.log" &
pids+=($!)
wait_for 10 socket ls "$tmp/munge"

node=twnode
cat > "$tmp/slurm.conf" <<CONF
ClusterName=telewalk
SlurmctldHost=$(hostname -s)(127.0.0.1)
SlurmctldPort=$ctl_port
SlurmdPort=$node_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$tmp/munge/munge.socket
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/log/slurmctld.log
SlurmdLogFile=$tmp/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MailProg=/bin/true
SchedulerParameters=batch_sched_delay=0
ReturnToService=2
NodeName=$node NodeAddr=127.0.0.1 CPUs=2 State=UNKNOWN
PartitionName=campaign Nodes=$node Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$tmp/slurm.conf"
slurmctld -D -f "$SLURM_CONF" &
pids+=($!)
wait_for 20 UP scontrol ping
slurmd -D -N "$node" -f "$SLURM_CONF" &
pids+=($!)
wait_for 20 idle sinfo -h -n "$node" -o %T
echo "cluster up in $SECONDS s: slurmctld :$ctl_port, slurmd :$node_port"

walk="$src/config/walk_short.toml"
short='sequence = ["walk 0.2", "stop"]
stand_s = 0.5
settle_s = 0.5'
cat > "$tmp/campaign.toml" <<CAMPAIGN
[campaign]
solvers = ["active-set"]
seeds = [1]
rates_hz = [100, 500]
timing = "measured"
timeout_s = 300
[scenarios.flat]
config = "$walk"
[scenarios.flat.scenario]
$short
[scenarios.slope]
config = "$walk"
[scenarios.slope.plant.terrain]
slope_deg = 3.0
[scenarios.slope.scenario]
$short
CAMPAIGN

t0=$SECONDS
"$exe" campaign --config "$tmp/campaign.toml" --dir "$tmp/store" --slurm --slurm-parallel 2 --json \
  > "$tmp/out.json" 2> "$tmp/err.txt" || { cat "$tmp/err.txt" >&2; fail "campaign --slurm exited $?"; }
echo "campaign through Slurm: $((SECONDS - t0)) s"
cat "$tmp/err.txt"

# The four results came back through Slurm: one array of 4 tasks (2 per rate), each task's log, each job
# completed at its own control period, and a verdict per rate (the table's and DIR/verdict.json).
python3 - "$tmp" <<'PY' || fail "results"
import glob, json, sys
tmp = sys.argv[1]
out = json.load(open(tmp + "/out.json"))
assert out["engine"] == "slurm", out["engine"]
assert out["jobs_total"] == 4 and out["jobs_run"] == 4, (out["jobs_total"], out["jobs_run"])
assert not out["failed_jobs"], out["failed_jobs"]
assert sum(r["runs"] for r in out["results"]) == 4
assert sorted((r["rate_hz"], r["scenario"]) for r in out["results"]) == \
    [(100, "flat"), (100, "slope"), (500, "flat"), (500, "slope")], out["results"]
assert all(r["runs"] == 1 and r["runs_timed"] == 1 for r in out["results"]), out["results"]
assert sorted(v["rate_hz"] for v in out["verdict"]) == [100, 500], out["verdict"]
for v in out["verdict"]:  # active-set is either a candidate or rejected with its reasons, at each rate
    names = [c["solver"] for c in v["candidates"]] + [r["solver"] for r in v["rejected"]]
    assert names == ["active-set"], v
    assert all(r["reasons"] for r in v["rejected"]), v
verdict = json.load(open(tmp + "/store/verdict.json"))
assert [v["rate_hz"] for v in verdict["verdict"]] == [v["rate_hz"] for v in out["verdict"]], verdict
jobs = [json.load(open(f)) for f in glob.glob(tmp + "/store/jobs/*.json")]
assert len(jobs) == 4 and all(j["completed"] for j in jobs), [j.get("reason") for j in jobs]
# Each job walked at its rate, time-true: the summary's cycle count and timing say so.
for j in jobs:
    rate = 500 if ".500hz" in j["id"] else 100
    assert ".%dhz" % rate in j["id"], j["id"]
    t = j["summary"]["timing"]
    assert t["mode"] == "measured", t
    # (a deadline miss skips a period boundary: fewer cycles than boundaries, never more)
    boundaries = rate * j["summary"]["simulated_s"]
    assert 0.8 * boundaries <= j["summary"]["cycles"] <= boundaries + 2, (j["id"], j["summary"]["cycles"], boundaries)
rates = sorted({r["rate_hz"] for r in out["results"]})
print("slurm campaign: 4 jobs through one array at", rates, "Hz, all completed; verdict:",
      [(v["rate_hz"], [c["solver"] for c in v["candidates"]], v["rejected"]) for v in out["verdict"]])
logs = glob.glob(tmp + "/store/slurm/round-0-*.log")
assert len(logs) == 4, logs
assert all("completed" in open(f).read() for f in logs), [open(f).read() for f in logs]
lines = open(tmp + "/store/slurm/round-0.jobs").read().splitlines()
assert len(lines) == 4, lines
PY
grep -q -- "--array=0-3%2" "$tmp/store/slurm/round-0.sh" || fail "array script: $(cat "$tmp/store/slurm/round-0.sh")"
echo PASS
