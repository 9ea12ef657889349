#!/usr/bin/env bash
# A single-node Slurm cluster on this machine, for trying lumen's array jobs and for CI.
#
#   bash tools/slurm/cluster.sh up     # install slurm-wlm and munge if missing, start, wait until idle
#   bash tools/slurm/cluster.sh down   # stop what `up` started, remove its state
#
# Everything lives in $LUMEN_SLURM_DIR (default /tmp/lumen-slurm): slurm.conf, state, logs and
# pid files. Point the Slurm commands at it with `export SLURM_CONF=$LUMEN_SLURM_DIR/slurm.conf`
# (`up` prints the line). Runs as root (apt-get, munged, slurmd); only processes whose pid
# files it wrote are stopped.
set -euo pipefail

dir=${LUMEN_SLURM_DIR:-/tmp/lumen-slurm}
conf=$dir/slurm.conf
munge_dir=$dir/munge

install() {
    if command -v slurmctld >/dev/null && command -v slurmd >/dev/null && command -v munged >/dev/null; then
        return
    fi
    export DEBIAN_FRONTEND=noninteractive
    # Another apt-get may hold the lock for a while on a shared machine: wait for it.
    apt-get -o DPkg::Lock::Timeout=300 update -qq
    apt-get -o DPkg::Lock::Timeout=300 install -y -qq --no-install-recommends slurm-wlm munge >/dev/null
}

write_conf() {
    # The node as slurmd sees it (CPUs, sockets, cores, memory), renamed `localhost`.
    local node
    node=$(slurmd -C | head -n 1 | sed 's/^NodeName=[^ ]*/NodeName=localhost/')
    cat >"$conf" <<CONF
# Written by tools/slurm/cluster.sh: one node, no cgroups, no accounting.
ClusterName=lumen
SlurmctldHost=$(hostname -s)(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$munge_dir/munge.socket.2
CredType=cred/munge
StateSaveLocation=$dir/ctld
SlurmdSpoolDir=$dir/d
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
SlurmctldPort=${LUMEN_SLURM_PORT:-6817}
SlurmdPort=$(( ${LUMEN_SLURM_PORT:-6817} + 1 ))
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
MpiDefault=none
ReturnToService=2
# Short waits: a test cluster should answer quickly.
SlurmctldTimeout=10
SlurmdTimeout=10
MessageTimeout=10
MinJobAge=600
$node State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
}

up() {
    install
    if [[ -f $dir/slurmctld.pid ]] && kill -0 "$(cat "$dir/slurmctld.pid")" 2>/dev/null; then
        echo "cluster.sh: $dir already holds a running cluster; run 'cluster.sh down' first" >&2
        exit 1
    fi
    # Left over from a cluster that was not stopped (a killed CI run): stop what is left.
    [[ -d $dir ]] && down >/dev/null
    mkdir -p "$dir/ctld" "$dir/d" "$munge_dir"
    chmod 0755 "$dir"
    # munge: our own key and socket, so a system munged (if any) is left alone.
    chown munge:munge "$munge_dir"
    chmod 0711 "$munge_dir"
    dd if=/dev/urandom of="$munge_dir/munge.key" bs=1024 count=1 status=none
    chown munge:munge "$munge_dir/munge.key"
    chmod 0400 "$munge_dir/munge.key"
    runuser -u munge -- munged --key-file="$munge_dir/munge.key" --socket="$munge_dir/munge.socket.2" \
        --pid-file="$munge_dir/munged.pid" --log-file="$munge_dir/munged.log" --seed-file="$munge_dir/munge.seed"
    write_conf
    export SLURM_CONF=$conf
    slurmctld -f "$conf"
    slurmd -f "$conf" -N localhost
    for _ in $(seq 1 120); do
        state=$(sinfo -h -n localhost -o %T 2>/dev/null || true)
        if [[ $state == idle ]]; then
            echo "cluster.sh: node localhost idle; export SLURM_CONF=$conf"
            return
        fi
        sleep 0.25
    done
    echo "cluster.sh: the node did not become idle (state: ${state:-none}); logs in $dir" >&2
    tail -n 20 "$dir/slurmctld.log" "$dir/slurmd.log" >&2 || true
    exit 1
}

stop_pid_file() {
    local file=$1 pid
    [[ -f $file ]] || return 0
    pid=$(cat "$file")
    if [[ $pid =~ ^[0-9]+$ ]] && kill -0 "$pid" 2>/dev/null; then
        kill "$pid"
        for _ in $(seq 1 40); do
            kill -0 "$pid" 2>/dev/null || return 0
            sleep 0.25
        done
        kill -9 "$pid" 2>/dev/null || true
    fi
}

down() {
    if [[ -f $conf ]]; then
        SLURM_CONF=$conf scancel --user="$(id -un)" 2>/dev/null || true
    fi
    stop_pid_file "$dir/slurmd.pid"
    stop_pid_file "$dir/slurmctld.pid"
    stop_pid_file "$munge_dir/munged.pid"
    rm -rf "$dir"
    echo "cluster.sh: stopped; $dir removed"
}

case ${1:-} in
    up) up ;;
    down) down ;;
    *)
        echo "usage: $0 up|down" >&2
        exit 2
        ;;
esac
