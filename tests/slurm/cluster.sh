#!/usr/bin/env bash
# A one-node Slurm cluster on loopback, for the tests (tests/slurm.rs) and
# by hand: `tests/slurm/cluster.sh start DIR` and `... stop DIR`.
#
# Everything lives in DIR (made if missing; a fresh temporary folder is
# best): slurm.conf, a munge key made for this cluster, munged's socket,
# seed, pid and log, slurmctld's state and slurmd's spool, their pid and
# log files. Nothing is written under /etc, /var or /run, and `stop`
# kills the three daemons by their pid files and removes DIR's runtime
# files, so no root-only leftovers remain (DIR itself is the caller's).
#
# Needs Debian's slurm-wlm and munge (`apt-get install -y slurm-wlm munge`).
# Run as root (slurmd starts jobs as their user); the jobs then run as the
# user who submits them. Clients find the cluster with
# `SLURM_CONF=DIR/slurm.conf`, which `start` prints as a shell line.
set -euo pipefail

usage() { echo "usage: $0 start|stop|status DIR" >&2; exit 2; }
[ $# -eq 2 ] || usage
cmd=$1
dir=$(mkdir -p "$2" && cd "$2" && pwd)
conf=$dir/slurm.conf

pid_of() { [ -f "$dir/$1.pid" ] && cat "$dir/$1.pid" || true; }

stop() {
    # slurmd first (it holds the jobs), then the controller, then munge.
    for d in slurmd slurmctld munged; do
        local p
        p=$(pid_of "$d")
        if [ -n "$p" ] && kill -0 "$p" 2>/dev/null; then
            kill "$p" 2>/dev/null || true
            for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
            kill -9 "$p" 2>/dev/null || true
        fi
        rm -f "$dir/$d.pid"
    done
    rm -rf "$dir/state" "$dir/spool" "$dir/munge"
}

start() {
    for p in slurmctld slurmd munged mungekey sbatch; do
        command -v "$p" >/dev/null || { echo "$0: $p not found (apt-get install -y slurm-wlm munge)" >&2; exit 3; }
    done
    stop
    mkdir -p "$dir/state" "$dir/spool" "$dir/munge" "$dir/log"
    chmod 700 "$dir/munge"
    # A key for this cluster alone, not /etc/munge/munge.key.
    mungekey --create --keyfile="$dir/munge/munge.key" --force
    chmod 600 "$dir/munge/munge.key"
    munged --force --socket="$dir/munge/munge.sock" --key-file="$dir/munge/munge.key" \
        --pid-file="$dir/munged.pid" --seed-file="$dir/munge/munged.seed" \
        --log-file="$dir/log/munged.log"
    local cpus mem user
    cpus=$(nproc)
    # RealMemory in MB, a little under the physical memory (slurmd refuses
    # a node that declares more than it has).
    mem=$(( $(awk '/^MemTotal:/ {print $2}' /proc/meminfo) / 1024 * 9 / 10 ))
    user=$(id -un)
    cat > "$conf" <<CONF
# A one-node test cluster (tests/slurm/cluster.sh): loopback, no cgroups.
ClusterName=daylight-test
SlurmctldHost=localhost(127.0.0.1)
SlurmUser=$user
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$dir/munge/munge.sock
SlurmctldPort=16817
SlurmdPort=16818
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SwitchType=switch/none
MpiDefault=none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
SchedulerType=sched/backfill
MinJobAge=600
SlurmctldTimeout=30
SlurmdTimeout=30
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
    # An empty cgroup.conf keeps slurmd from reading /etc/slurm's.
    : > "$dir/cgroup.conf"
    SLURM_CONF=$conf slurmctld -f "$conf"
    SLURM_CONF=$conf slurmd -f "$conf" -N localhost
    # Wait for the node to be idle.
    for _ in $(seq 100); do
        if SLURM_CONF=$conf sinfo -h -N -o '%t' 2>/dev/null | grep -q '^idle'; then
            echo "export SLURM_CONF=$conf"
            return 0
        fi
        sleep 0.2
    done
    echo "$0: the node did not become idle; logs in $dir/log" >&2
    SLURM_CONF=$conf sinfo -N >&2 || true
    tail -20 "$dir/log/slurmctld.log" "$dir/log/slurmd.log" >&2 || true
    stop
    exit 1
}

case $cmd in
    start) start ;;
    stop) stop ;;
    status) SLURM_CONF=$conf sinfo -N ;;
    *) usage ;;
esac
