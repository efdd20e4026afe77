#!/usr/bin/env bash
# tools/slurm-local.sh start|stop|status: a throwaway single-node Slurm cluster (munged,
# slurmctld, slurmd) on this machine, for `shepherd slurm` tests. Debian's packages, as root,
# without systemd. `start` installs what is missing, starts the daemons this script owns and
# waits until the node is idle; `stop` cancels every job and stops those daemons (by pid).
# Both are idempotent. State lives under $SLURM_LOCAL_DIR (default /tmp/shepherd-slurm),
# besides /etc/slurm/slurm.conf, /etc/munge/munge.key and /run/munge.
#
# Pitfalls this handles: munged refuses directories and keys with loose permissions;
# cgroup process tracking silently kills jobs in a container (proctrack/linuxproc and
# task/none instead); a node whose configured shape differs from `slurmd -C` is drained;
# the default batch_sched_delay holds array tasks back; without kill_invalid_depend a failed
# task leaves the stages waiting on it pending forever.
set -euo pipefail

BASE=${SLURM_LOCAL_DIR:-/tmp/shepherd-slurm}
CONF=/etc/slurm/slurm.conf
NODE=$(hostname -s)

log() { printf '[slurm-local] %s\n' "$*" >&2; }
die() { log "cannot start a local Slurm: $*"; exit 1; }
alive() { # alive PIDFILE NAME: the pid if the file names a live process called NAME
  local p
  p=$(cat "$1" 2>/dev/null || true); p=${p//[!0-9]/}
  [[ -n $p && $(cat /proc/"$p"/comm 2>/dev/null || true) == "$2"* ]] && echo "$p"
}
wait_for() { # wait_for SECONDS WHAT CMD...
  local secs=$1 what=$2 i; shift 2
  for ((i = 0; i < secs * 5; i++)); do "$@" >/dev/null 2>&1 && return 0; sleep 0.2; done
  tail -n 20 "$BASE"/log/*.log >&2 2>/dev/null || true
  die "timed out waiting for $what"
}

start() {
  [[ $(id -u) == 0 ]] || die "needs root (installs packages, starts daemons)"
  mkdir -p "$BASE/log"
  if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null ||
     ! command -v sbatch >/dev/null || ! command -v munged >/dev/null; then
    log "installing slurmctld slurmd slurm-client munge"
    export DEBIAN_FRONTEND=noninteractive
    apt-get install -y -q --no-install-recommends slurmctld slurmd slurm-client munge \
      >"$BASE/apt.log" 2>&1 ||
      { apt-get update -q >>"$BASE/apt.log" 2>&1 &&
        apt-get install -y -q --no-install-recommends slurmctld slurmd slurm-client munge \
          >>"$BASE/apt.log" 2>&1; } || { tail -n 5 "$BASE/apt.log" >&2; die "apt-get failed"; }
  fi
  if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
    install -d -o munge -g munge -m 0700 /etc/munge /var/log/munge
    install -d -o munge -g munge -m 0711 /var/lib/munge
    install -d -o munge -g munge -m 0755 /run/munge
    [[ -s /etc/munge/munge.key ]] || runuser -u munge -- mungekey --create --keyfile=/etc/munge/munge.key
    chown munge:munge /etc/munge/munge.key; chmod 0400 /etc/munge/munge.key
    runuser -u munge -- /usr/sbin/munged
    cp /run/munge/munged.pid "$BASE/munged.pid"
    wait_for 10 munged sh -c 'munge -n | unmunge'
  fi
  if [[ -z $(alive "$BASE/slurmctld.pid" slurmctld) ]]; then
    rm -rf "$BASE/state" "$BASE/spool"; mkdir -p "$BASE/state" "$BASE/spool"
    local shape mem
    shape=$(slurmd -C | head -n 1)
    mem=$(grep -o 'RealMemory=[0-9]*' <<<"$shape"); mem=$(( ${mem#RealMemory=} * 95 / 100 ))
    mkdir -p "$(dirname "$CONF")"
    cat >"$CONF" <<CONF
# written by tools/slurm-local.sh
ClusterName=local
SlurmctldHost=${NODE}(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
StateSaveLocation=$BASE/state
SlurmdSpoolDir=$BASE/spool
SlurmctldPidFile=$BASE/slurmctld.pid
SlurmdPidFile=$BASE/slurmd.pid
SlurmctldLogFile=$BASE/log/slurmctld.log
SlurmdLogFile=$BASE/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
SchedulerParameters=batch_sched_delay=0
DependencyParameters=kill_invalid_depend
ReturnToService=2
MpiDefault=none
MailProg=/bin/true
KillWait=5
NodeName=${NODE} NodeAddr=127.0.0.1 $(grep -o 'CPUs=.*ThreadsPerCore=[0-9]*' <<<"$shape") RealMemory=${mem} State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
    slurmctld
    wait_for 30 slurmctld sh -c 'scontrol ping | grep -q "is UP"'
  fi
  [[ -n $(alive "$BASE/slurmd.pid" slurmd) ]] || slurmd
  wait_for 30 "node $NODE idle" sh -c "[ \"\$(sinfo -h -n $NODE -o %T)\" = idle ]"
  log "cluster up: partition debug, node $NODE"
}

stop() {
  if [[ -n $(alive "$BASE/slurmctld.pid" slurmctld) ]]; then
    scancel --partition=debug 2>/dev/null || true
    for ((i = 0; i < 50; i++)); do [[ -z $(squeue -h 2>/dev/null) ]] && break; sleep 0.2; done
  fi
  local f name p i
  for f in slurmd slurmctld munged; do
    p=$(alive "$BASE/$f.pid" "$f") || true
    [[ -n $p ]] || continue
    kill -TERM "$p" 2>/dev/null || true
    for ((i = 0; i < 75; i++)); do [[ -d /proc/$p ]] || break; sleep 0.2; done
    [[ -d /proc/$p ]] && kill -KILL "$p" 2>/dev/null || true
    rm -f "$BASE/$f.pid"
  done
  log "stopped"
}

case ${1:-} in
  start) start ;;
  stop) stop ;;
  status) for f in munged slurmctld slurmd; do
            if p=$(alive "$BASE/$f.pid" "$f"); then echo "$f running (pid $p)"; else echo "$f not running"; fi
          done ;;
  *) echo "usage: $0 start|stop|status" >&2; exit 2 ;;
esac
