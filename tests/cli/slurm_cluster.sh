# A one-node Slurm cluster on localhost for pitlab's tests and benchmarks, to be sourced:
# `start_slurm_cluster` starts munged + slurmctld + slurmd under a temporary folder $W (nothing
# written to /etc; the set-up of ../shared/recipes/slurm-one-node.sh: linuxproc process tracking
# and no task plugin, since the cgroup plugins fail in containers), exports SLURM_CONF and waits
# until the node is idle, or returns 77 with a message where Slurm is missing or does not come up;
# the daemons are stopped and $W removed on exit.
start_slurm_cluster() {
  local p
  for p in munged slurmctld slurmd sbatch sinfo; do
    command -v "$p" >/dev/null || [ -x "/usr/sbin/$p" ] || { echo "SKIPPED: Slurm is not installed ($p missing: apt-get install slurm-wlm munge)"; return 77; }
  done
  [ "$(id -u)" = 0 ] || { echo "SKIPPED: the one-node cluster runs its daemons as root"; return 77; }
  W=$(mktemp -d -t pitlab-slurm.XXXXXX)
  chmod 755 "$W"
  HOST=$(hostname -s)
  mkdir -p "$W"/{munge,state,spool,log}
  SOCK="$W/munge/munge.socket.2"
  chmod 711 "$W/munge"
  dd if=/dev/urandom of="$W/munge/munge.key" bs=1 count=1024 status=none
  chmod 400 "$W/munge/munge.key"
  /usr/sbin/munged --force --socket="$SOCK" --key-file="$W/munge/munge.key" --pid-file="$W/munge/munged.pid" \
    --log-file="$W/log/munged.log" --seed-file="$W/munge/munged.seed" --origin=127.0.0.1 || { echo "SKIPPED: munged does not start"; return 77; }
  for i in $(seq 50); do [ -S "$SOCK" ] && break; sleep 0.1; done
  MUNGE_PID=$(cat "$W/munge/munged.pid" 2>/dev/null || true)

  export SLURM_CONF="$W/slurm.conf"
  cat > "$SLURM_CONF" <<CONF
ClusterName=pitlab
SlurmctldHost=${HOST}(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=${SOCK}
StateSaveLocation=$W/state
SlurmdSpoolDir=$W/spool
SlurmctldPidFile=$W/slurmctld.pid
SlurmdPidFile=$W/slurmd.pid
SlurmctldLogFile=$W/log/slurmctld.log
SlurmdLogFile=$W/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SwitchType=switch/none
MpiDefault=none
MailProg=/bin/true
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
SlurmdTimeout=30
NodeName=${HOST} NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=debug Nodes=${HOST} Default=YES MaxTime=INFINITE State=UP
CONF

  stop_pids() {
    local p i alive
    for p in "$@"; do [ -n "$p" ] && kill "$p" 2>/dev/null || true; done
    for i in $(seq 100); do
      alive=0
      for p in "$@"; do [ -n "$p" ] && kill -0 "$p" 2>/dev/null && alive=1; done
      [ $alive = 0 ] && return 0
      sleep 0.1
    done
    for p in "$@"; do [ -n "$p" ] && kill -9 "$p" 2>/dev/null || true; done
  }
  cleanup() {
    stop_pids "$(cat "$W/slurmd.pid" 2>/dev/null || true)" "$(cat "$W/slurmctld.pid" 2>/dev/null || true)"
    stop_pids "${MUNGE_PID:-}"
    rm -rf "$W"
  }
  trap cleanup EXIT

  /usr/sbin/slurmctld || { echo "SKIPPED: slurmctld does not start"; return 77; }
  /usr/sbin/slurmd || { echo "SKIPPED: slurmd does not start"; return 77; }
  DEADLINE=$((SECONDS + 60))
  state=""
  while [ $SECONDS -lt $DEADLINE ]; do
    state=$(sinfo -h -n "$HOST" -o %T 2>/dev/null || true)
    [ "$state" = idle ] && break
    sleep 0.5
  done
  [ "$state" = idle ] || { tail -n 5 "$W"/log/*.log; echo "SKIPPED: the one-node cluster did not come up (node state '$state')"; return 77; }
  echo "one-node Slurm cluster up on $HOST"
}
