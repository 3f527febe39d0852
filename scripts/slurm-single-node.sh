#!/usr/bin/env bash
# A single-node Slurm on this machine, for tests/study.rs's Slurm test and for trying
# `brash study --slurm` without a cluster: Debian's slurm-wlm and munge, one node (this host) with
# all its cores in one partition `brash`, no accounting, no cgroups (ProctrackType=linuxproc,
# TaskPlugin=task/none: works in containers). Run as root; idempotent (a running Slurm with this
# configuration is left as it is).
#
#   scripts/slurm-single-node.sh          # install if needed, configure, start
#   scripts/slurm-single-node.sh stop     # stop the daemons
set -euo pipefail

if [[ "${1:-}" == stop ]]; then
    pkill -x slurmctld || true
    pkill -x slurmd || true
    exit 0
fi
if [[ $(id -u) -ne 0 ]]; then
    echo "slurm-single-node: run as root (it installs packages and starts daemons)" >&2
    exit 2
fi
if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge >/dev/null
fi

host=$(hostname -s)
cpus=$(nproc)
# Memory Slurm may hand out, MB: what the machine has less 1 GB.
mem=$(( $(awk '/MemTotal/ {print int($2 / 1024)}' /proc/meminfo) - 1024 ))
mkdir -p /etc/slurm /var/spool/slurmctld /var/spool/slurmd /var/log/slurm
chown slurm:slurm /var/spool/slurmctld /var/log/slurm 2>/dev/null || true
conf=/etc/slurm/slurm.conf
cat > "$conf.new" <<CONF
# Written by brash's scripts/slurm-single-node.sh: one node, no accounting, no cgroups.
ClusterName=brash
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
SlurmctldPidFile=/run/slurmctld.pid
SlurmdPidFile=/run/slurmd.pid
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SlurmctldTimeout=30
SlurmdTimeout=30
InactiveLimit=0
MinJobAge=300
KillWait=10
Waittime=0
NodeName=$host CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=brash Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
changed=1
if [[ -f "$conf" ]] && cmp -s "$conf" "$conf.new"; then changed=0; fi
mv "$conf.new" "$conf"

# munge: a key, and the daemon as the munge user.
if [[ ! -s /etc/munge/munge.key ]]; then
    dd if=/dev/urandom bs=1 count=1024 of=/etc/munge/munge.key status=none
fi
chown munge:munge /etc/munge/munge.key && chmod 400 /etc/munge/munge.key
mkdir -p /run/munge && chown munge:munge /run/munge
if ! pgrep -x munged >/dev/null; then
    su -s /bin/sh munge -c /usr/sbin/munged
fi

if [[ $changed -eq 1 ]]; then
    pkill -x slurmctld || true
    pkill -x slurmd || true
    sleep 1
fi
pgrep -x slurmctld >/dev/null || slurmctld
pgrep -x slurmd >/dev/null || slurmd
# Ready when the node is idle (or mixed/allocated: already running jobs).
for _ in $(seq 1 60); do
    state=$(sinfo -h -N -o '%T' 2>/dev/null | head -1 || true)
    case "$state" in
        idle*|mixed*|allocated*) echo "slurm-single-node: node $host ($cpus CPUs) $state"; exit 0 ;;
    esac
    scontrol update nodename="$host" state=resume >/dev/null 2>&1 || true
    sleep 1
done
echo "slurm-single-node: the node did not come up (state '${state:-none}'); see /var/log/slurm/" >&2
exit 1
