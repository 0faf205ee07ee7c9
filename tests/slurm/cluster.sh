#!/bin/sh
# hertzchain — a one-node Slurm cluster in a temporary directory, for the
# Slurm executor's end-to-end tests and .ci/run.
#
# Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
#
#   tests/slurm/cluster.sh start DIR   write DIR/slurm.conf (free ports, this
#                                      machine's short hostname, CPUs and
#                                      memory), start munged if none runs,
#                                      slurmctld and slurmd; wait until the
#                                      node is idle; print "SLURM_CONF=…"
#   tests/slurm/cluster.sh stop DIR    stop what start started (by the pids
#                                      it recorded), never anything else;
#                                      munged (shared by every cluster on
#                                      the machine) only with
#                                      HC_CLUSTER_STOP_MUNGE=1
#   tests/slurm/cluster.sh check       exit 0 when a cluster can be started
#                                      here (root, Slurm and munge
#                                      installed), else 77 with the reason
#
# Needs root (SlurmUser=root and SlurmdUser=root: no slurm account, no
# cgroups).  Accounting storage is off, so sacct has nothing: the executor
# must not need it.  Every file (state, spool, logs, pids) lives under DIR;
# several clusters can run at once (each has its own ports and ClusterName).
set -eu

die() { echo "cluster.sh: $*" >&2; exit 1; }

check() {
    [ "$(id -u)" = 0 ] || { echo "cluster.sh: not root: cannot run slurmctld/slurmd as SlurmUser=root" >&2; return 77; }
    for b in slurmctld slurmd munged sbatch squeue scancel scontrol; do
        command -v "$b" >/dev/null 2>&1 || [ -x "/usr/sbin/$b" ] || {
            echo "cluster.sh: $b not installed (apt-get install slurm-wlm munge)" >&2; return 77; }
    done
    return 0
}

# Two TCP ports nobody uses now, below the kernel's ephemeral range (a
# port the kernel hands out for port 0 may be taken by the next outgoing
# connection, slurmctld's own among them, before slurmd binds it).
free_ports() {
    python3 - <<'PY'
import random, socket
lo = int(open("/proc/sys/net/ipv4/ip_local_port_range").read().split()[0])
got = []
while len(got) < 2:
    p = random.randrange(10000, max(lo, 10001))
    if p in got:
        continue
    s = socket.socket()
    try:
        s.bind(("0.0.0.0", p))
        got.append(p)
    except OSError:
        pass
    finally:
        s.close()
print(*got)
PY
}

start() {
    dir=$1
    check || exit $?
    PATH=$PATH:/usr/sbin; export PATH
    mkdir -p "$dir/state" "$dir/spool" "$dir/log" "$dir/run"
    dir=$(cd "$dir" && pwd)
    host=$(hostname -s)
    cpus=$(nproc)
    mem=$(awk '/MemTotal/ { printf "%d", $2 / 1024 * 0.8 }' /proc/meminfo)
    set -- $(free_ports)
    p1=$1 p2=$2
    name=hc$(printf '%s' "$dir" | cksum | cut -c1-6)
    cat >"$dir/slurm.conf" <<CONF
ClusterName=$name
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
SchedulerType=sched/backfill
MpiDefault=none
ReturnToService=2
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/run/slurmctld.pid
SlurmdPidFile=$dir/run/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
SlurmctldPort=$p1
SlurmdPort=$p2
MinJobAge=300
KillWait=5
DefMemPerCPU=1000
# A requeued job waits cred_expire seconds before it may start again
# (default 120): short, so the requeue test does not idle.
AuthInfo=cred_expire=10
NodeName=$host CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=hc Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
    # munged: one per machine (its socket is fixed); started only when none
    # answers, and then recorded so that stop ends only ours.
    if ! munge -n >/dev/null 2>&1; then
        [ -f /etc/munge/munge.key ] || mungekey --create >/dev/null 2>&1 || create-munge-key >/dev/null 2>&1 \
            || die "cannot create /etc/munge/munge.key"
        mkdir -p /run/munge /var/log/munge /var/lib/munge
        chown munge:munge /run/munge /var/log/munge /var/lib/munge 2>/dev/null || true
        chmod 0755 /run/munge
        munged --force
        for _ in 1 2 3 4 5 6 7 8 9 10; do munge -n >/dev/null 2>&1 && break; sleep 0.2; done
        munge -n >/dev/null 2>&1 || die "munged does not answer"
        pgrep -o -x munged >"$dir/run/munged.pid" || true
    fi
    SLURM_CONF=$dir/slurm.conf; export SLURM_CONF
    slurmctld -f "$SLURM_CONF"
    slurmd -f "$SLURM_CONF"
    # Idle node = jobs can run.  ~2-5 s on an idle machine.
    i=0
    while :; do
        st=$(sinfo -h -N -o '%t' 2>/dev/null | head -n1 || true)
        case $st in idle*|mix*|alloc*) break ;; esac
        i=$((i + 1))
        if [ $i -gt 150 ]; then
            echo "cluster.sh: the node did not become idle (state '$st'); logs in $dir/log" >&2
            stop "$dir"; exit 1
        fi
        sleep 0.2
    done
    echo "SLURM_CONF=$SLURM_CONF"
}

# End a process by its recorded pid, waiting up to 10 s.
end_pid() {
    f=$1
    [ -s "$f" ] || return 0
    pid=$(cat "$f")
    kill "$pid" 2>/dev/null || { rm -f "$f"; return 0; }
    i=0
    while kill -0 "$pid" 2>/dev/null && [ $i -lt 50 ]; do sleep 0.2; i=$((i + 1)); done
    kill -9 "$pid" 2>/dev/null || true
    rm -f "$f"
}

stop() {
    dir=$1
    [ -d "$dir/run" ] || return 0
    end_pid "$dir/run/slurmd.pid"
    end_pid "$dir/run/slurmctld.pid"
    # munged serves every cluster on the machine (one socket): ended only
    # when asked (.ci/run's final stop), and only if this start made it.
    if [ "${HC_CLUSTER_STOP_MUNGE:-0}" = 1 ]; then
        end_pid "$dir/run/munged.pid"
    fi
}

case ${1:-} in
start) [ $# = 2 ] || die "usage: cluster.sh start DIR"; start "$2" ;;
stop) [ $# = 2 ] || die "usage: cluster.sh stop DIR"; stop "$2" ;;
check) check ;;
*) die "usage: cluster.sh start|stop DIR | check" ;;
esac
