#!/bin/bash
# A single-node Slurm cluster on this machine, for CI and for trying the plan's scripts before a real cluster:
# munged, slurmctld and slurmd on localhost, every file (key, socket, config, state, logs) in one directory.
#
#   scripts/slurm/local-cluster.sh start DIR   # prints the `export SLURM_CONF=…` line to use the cluster
#   scripts/slurm/local-cluster.sh stop DIR    # stops all three daemons and leaves nothing running
#
# Needs Debian's slurm-wlm and munge packages (apt-get install slurm-wlm munge) and root, as CI has: the daemons
# run as the user who starts them. One partition, `local`, with every core of the machine.
#
# One setting is for this test cluster rather than a shared one: SchedulerParameters=batch_sched_delay=0.
# Slurm's default (3 s) lets slurmctld put off starting batch jobs, which a busy cluster wants; on one idle node it
# is 3 s lost per round of array tasks (measured: trivial tasks started every 3.0 s with the default, every 1.0 s
# with 0, the controller's one-second background cycle). sched/builtin measured no faster than sched/backfill,
# so the backfill scheduler real clusters run is kept.
set -euo pipefail

usage() {
    echo "usage: $0 start|stop DIR" >&2
    exit 2
}
[ $# -eq 2 ] || usage
action=$1
dir=$(realpath -m "$2")

stop() {
    # Each daemon by its pid file; whatever already stopped is fine.
    for daemon in slurmd slurmctld munged; do
        pid_file="$dir/$daemon.pid"
        if [ -f "$pid_file" ]; then
            pid=$(cat "$pid_file")
            if kill "$pid" 2>/dev/null; then
                for _ in $(seq 1 100); do
                    kill -0 "$pid" 2>/dev/null || break
                    sleep 0.1
                done
                kill -9 "$pid" 2>/dev/null || true
            fi
            rm -f "$pid_file"
        fi
    done
}

start() {
    for program in munged mungekey slurmctld slurmd sbatch sinfo; do
        command -v "$program" >/dev/null || {
            echo "$0: $program not found: install Debian's slurm-wlm and munge packages" >&2
            exit 1
        }
    done
    if [ -e "$dir/slurm.conf" ]; then
        echo "$0: $dir already holds a cluster; stop it first or give another directory" >&2
        exit 1
    fi
    mkdir -p "$dir"/{state,spool,munge}
    chmod 700 "$dir/munge"
    mungekey --create --keyfile="$dir/munge/munge.key"
    munged --force --key-file="$dir/munge/munge.key" --socket="$dir/munge/munge.socket" \
        --pid-file="$dir/munged.pid" --log-file="$dir/munged.log" --seed-file="$dir/munge/munged.seed"

    host=$(hostname -s)
    cpus=$(nproc)
    memory_mb=$(awk '/MemTotal/ { print int($2 / 1024 * 0.9) }' /proc/meminfo)
    user=$(id -un)
    cat >"$dir/slurm.conf" <<EOF
ClusterName=local
SlurmctldHost=$host
SlurmUser=$user
SlurmdUser=$user
AuthType=auth/munge
AuthInfo=socket=$dir/munge/munge.socket
CredType=cred/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SwitchType=switch/none
SchedulerType=sched/backfill
SchedulerParameters=batch_sched_delay=0
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
ReturnToService=2
SlurmctldTimeout=30
SlurmdTimeout=30
NodeName=$host CPUs=$cpus RealMemory=$memory_mb State=UNKNOWN
PartitionName=local Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
    export SLURM_CONF="$dir/slurm.conf"
    slurmctld -f "$SLURM_CONF"
    slurmd -f "$SLURM_CONF"
    # Ready when the node takes jobs.
    for _ in $(seq 1 100); do
        state=$(sinfo --noheader --format=%t 2>/dev/null || true)
        case "$state" in
            idle*|mix*|alloc*)
                echo "export SLURM_CONF=$SLURM_CONF"
                return 0
                ;;
        esac
        sleep 0.2
    done
    echo "$0: the node did not come up (state: ${state:-none}); logs in $dir" >&2
    tail -n 20 "$dir"/slurmctld.log "$dir"/slurmd.log >&2 || true
    stop
    exit 1
}

case "$action" in
    start) start ;;
    stop) stop ;;
    *) usage ;;
esac
