#!/usr/bin/env bash
# A real one-node Slurm cluster on localhost, for the Slurm backend's tests and for trying
# `spinshear run --backend slurm` on a laptop.
#   scripts/slurm-local.sh start [STATE_DIR]   installs the packages if missing, starts
#                                              slurmctld and slurmd, waits until idle, and
#                                              prints `export SLURM_CONF=...`
#   scripts/slurm-local.sh stop  [STATE_DIR]   cancels jobs and stops the daemons
# Authentication is auth/none (no munge): the cluster is reachable only on 127.0.0.1.
# Accounting (sacct) is slurmdbd on a MariaDB of its own in STATE_DIR (TCP 127.0.0.1:6820,
# slurmdbd on 6819); where either is not installed the cluster runs without accounting and
# says so: squeue then forgets jobs MinJobAge after they end, and sacct has nothing.
set -euo pipefail
action=${1:-}
state=${2:-/tmp/spinshear-slurm}
conf=$state/slurm.conf
host=$(hostname -s)

install_packages() {
  local missing=()
  for p in slurmctld slurmd slurm-client slurmdbd mariadb-server; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  ((${#missing[@]} == 0)) && return 0
  local sudo_cmd=(); [[ $(id -u) -ne 0 ]] && sudo_cmd=(sudo)
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get -o DPkg::Lock::Timeout=600 update -q >&2
  "${sudo_cmd[@]}" apt-get install -y -q -o DPkg::Lock::Timeout=600 --no-install-recommends "${missing[@]}" >&2
}

# MariaDB and slurmdbd in the state folder; fails (returns 1) when they cannot start.
start_accounting() {
  command -v mariadbd >/dev/null && command -v slurmdbd >/dev/null || return 1
  if [[ ! -d $state/mysql/mysql ]]; then
    mariadb-install-db --no-defaults --datadir="$state/mysql" --user=root \
      --auth-root-authentication-method=socket --skip-test-db >"$state/mysql-install.log" 2>&1 ||
      return 1
  fi
  mariadbd --no-defaults --datadir="$state/mysql" --socket="$state/mysql.sock" --port=6820 \
    --bind-address=127.0.0.1 --skip-name-resolve --user=root --pid-file="$state/mariadbd.pid" \
    --log-error="$state/mariadbd.log" --innodb-buffer-pool-size=32M >/dev/null 2>&1 &
  for _ in $(seq 100); do
    mariadb --no-defaults --socket="$state/mysql.sock" -u root -e "SELECT 1" >/dev/null 2>&1 && break
    sleep 0.1
  done
  mariadb --no-defaults --socket="$state/mysql.sock" -u root -e "
    CREATE DATABASE IF NOT EXISTS slurm_acct_db;
    CREATE USER IF NOT EXISTS 'slurm'@'127.0.0.1' IDENTIFIED BY 'spinshear-local';
    GRANT ALL ON slurm_acct_db.* TO 'slurm'@'127.0.0.1';" || return 1
  cat >"$state/slurmdbd.conf" <<CONF
AuthType=auth/none
DbdHost=localhost
DbdAddr=127.0.0.1
DbdPort=6819
SlurmUser=root
StorageType=accounting_storage/mysql
StorageHost=127.0.0.1
StoragePort=6820
StorageUser=slurm
StoragePass=spinshear-local
StorageLoc=slurm_acct_db
PidFile=$state/slurmdbd.pid
LogFile=$state/slurmdbd.log
CONF
  chmod 600 "$state/slurmdbd.conf"
  SLURM_CONF=$conf slurmdbd || return 1  # reads slurmdbd.conf beside slurm.conf
  for _ in $(seq 100); do
    SLURM_CONF=$conf sacctmgr -i -n list cluster >/dev/null 2>&1 && break
    sleep 0.1
  done
  SLURM_CONF=$conf sacctmgr -i add cluster spinshear-local >/dev/null 2>&1 || true
  SLURM_CONF=$conf sacctmgr -n -P list cluster format=cluster 2>/dev/null | grep -qx spinshear-local
}

write_config() {
  local accounting=$1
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
$(if [[ $accounting == slurmdbd ]]; then
    echo "AccountingStorageType=accounting_storage/slurmdbd"
    echo "AccountingStorageHost=127.0.0.1"
    echo "AccountingStoragePort=6819"
  else
    echo "AccountingStorageType=accounting_storage/none"
  fi)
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
  for daemon in slurmd slurmctld slurmdbd mariadbd; do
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
    # slurm.conf first: slurmdbd and sacctmgr read it too.
    write_config slurmdbd
    if ! start_accounting; then
      stop_daemons
      write_config none
      echo "slurm-local: no accounting (slurmdbd or MariaDB did not start; see $state/slurmdbd.log):" \
        "sacct will have nothing" >&2
    fi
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
