#!/usr/bin/env bash
# A real one-node Slurm cluster on localhost, for the Slurm backend's tests and for trying
# `spinshear run --backend slurm` on a laptop.
#   scripts/slurm-local.sh start [STATE_DIR]   installs the packages if missing, starts
#                                              slurmctld and slurmd, waits until idle, and
#                                              prints `export SLURM_CONF=...`
#   scripts/slurm-local.sh stop  [STATE_DIR]   cancels jobs and stops both daemons
# Authentication is auth/none (no munge): the cluster is reachable only on 127.0.0.1.
set -euo pipefail
action=${1:-}
state=${2:-/tmp/spinshear-slurm}
conf=$state/slurm.conf
host=$(hostname -s)

install_packages() {
  local missing=()
  for p in slurmctld slurmd slurm-client; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  ((${#missing[@]} == 0)) && return 0
  local sudo_cmd=(); [[ $(id -u) -ne 0 ]] && sudo_cmd=(sudo)
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get -o DPkg::Lock::Timeout=600 update -q >&2
  "${sudo_cmd[@]}" apt-get install -y -q -o DPkg::Lock::Timeout=600 --no-install-recommends "${missing[@]}" >&2
}

write_config() {
  mkdir -p "$state"/{spool,ctld}
  chmod 755 "$state"
  local memory
  memory=$(awk '/MemAvailable/ {print int($2 / 1024 * 0.8)}' /proc/meminfo)
  cat >"$conf" <<CONF
ClusterName=spinshear-local
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/none
CredType=cred/none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MpiDefault=none
ReturnToService=2
SlurmctldPidFile=$state/slurmctld.pid
SlurmdPidFile=$state/slurmd.pid
SlurmctldLogFile=$state/slurmctld.log
SlurmdLogFile=$state/slurmd.log
StateSaveLocation=$state/ctld
SlurmdSpoolDir=$state/spool
SlurmctldPort=6817
SlurmdPort=6818
MinJobAge=300
NodeName=$host NodeAddr=127.0.0.1 CPUs=$(nproc) RealMemory=$memory State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
  echo "CgroupPlugin=cgroup/v1" >"$state/cgroup.conf"
}

stop_daemons() {
  if [[ -f $conf ]]; then
    SLURM_CONF=$conf scancel --user=root >/dev/null 2>&1 || true
  fi
  for daemon in slurmd slurmctld; do
    local pidfile=$state/$daemon.pid
    if [[ -f $pidfile ]]; then
      local pid
      pid=$(cat "$pidfile")
      kill "$pid" 2>/dev/null || true
      for _ in $(seq 50); do
        # A zombie (state Z) lingers a few seconds here: treat it as dead.
        local st
        st=$(ps -o stat= -p "$pid" 2>/dev/null || true)
        [[ -z $st || $st == Z* ]] && break
        sleep 0.1
      done
      rm -f "$pidfile"
    fi
  done
}

case $action in
  start)
    install_packages
    stop_daemons
    write_config
    slurmctld -f "$conf"
    slurmd -f "$conf" -N "$host"
    for _ in $(seq 100); do
      st=$(SLURM_CONF=$conf sinfo -h -n "$host" -o %T 2>/dev/null || true)
      if [[ $st == idle* ]]; then
        echo "export SLURM_CONF=$conf"
        exit 0
      fi
      sleep 0.2
    done
    echo "slurm-local: the node did not become idle; see $state/slurmctld.log and $state/slurmd.log" >&2
    exit 1
    ;;
  stop)
    stop_daemons
    ;;
  *)
    echo "usage: $0 start|stop [STATE_DIR]" >&2
    exit 2
    ;;
esac
