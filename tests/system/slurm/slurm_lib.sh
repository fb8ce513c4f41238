# A private single-node Slurm (slurmctld + slurmd + munged) in a temporary folder, for tests and
# the campaign benchmark: config, keys, spool, state and logs all live in $SLURM_TEST_DIR; the
# daemons listen on free ports and are stopped by their PIDs.
#   source slurm_lib.sh; slurm_start DIR || skip; ...; slurm_stop
# slurm_start returns 3 with the reason on stderr when the daemons cannot be started here.
SLURM_PIDS=()

free_port() { /usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])'; }

slurm_start() {
  local d="$1"
  for b in munged slurmctld slurmd sbatch squeue sinfo scontrol runuser; do
    command -v "$b" >/dev/null || [ -x "/usr/sbin/$b" ] || { echo "no $b (install slurm-wlm munge: tools/install_deps.sh)" >&2; return 3; }
  done
  [ "$(id -u)" = 0 ] || { echo "needs root (slurmd runs jobs as their user, munged as munge)" >&2; return 3; }
  id munge >/dev/null 2>&1 || { echo "no munge user (package munge)" >&2; return 3; }
  mkdir -p "$d"; chmod 755 "$d"
  SLURM_TEST_DIR="$(cd "$d" && pwd)"
  local m="$SLURM_TEST_DIR/munge"
  # munged wants its key folder private and its socket folder searchable by every user.
  mkdir -p "$m/key" "$SLURM_TEST_DIR"/{spool,state,log}
  chown -R munge:munge "$m"; chmod 755 "$m"; chmod 700 "$m/key"
  dd if=/dev/urandom of="$m/key/munge.key" bs=1024 count=1 status=none
  chown munge:munge "$m/key/munge.key"; chmod 400 "$m/key/munge.key"
  runuser -u munge -- /usr/sbin/munged --socket="$m/munge.socket" --key-file="$m/key/munge.key" \
    --pid-file="$m/munged.pid" --log-file="$m/munged.log" --seed-file="$m/key/munged.seed" \
    || { echo "munged did not start: $(tail -2 "$m/munged.log" 2>/dev/null)" >&2; return 3; }
  for _ in $(seq 50); do [ -s "$m/munged.pid" ] && [ -S "$m/munge.socket" ] && break; sleep 0.1; done
  [ -s "$m/munged.pid" ] || { echo "munged wrote no pid file" >&2; return 3; }
  SLURM_PIDS+=("$(cat "$m/munged.pid")")
  local host mem cpus
  host="$(hostname -s)"; cpus="$(nproc)"
  mem=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 - 1024 ))
  export SLURM_CONF="$SLURM_TEST_DIR/slurm.conf"
  cat > "$SLURM_CONF" <<CONF
ClusterName=polibot-test
SlurmctldHost=$host
SlurmctldPort=$(free_port)
SlurmdPort=$(free_port)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$m/munge.socket
CredType=cred/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
ReturnToService=2
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/backfill
StateSaveLocation=$SLURM_TEST_DIR/state
SlurmdSpoolDir=$SLURM_TEST_DIR/spool
SlurmctldPidFile=$SLURM_TEST_DIR/slurmctld.pid
SlurmdPidFile=$SLURM_TEST_DIR/slurmd.pid
SlurmctldLogFile=$SLURM_TEST_DIR/log/slurmctld.log
SlurmdLogFile=$SLURM_TEST_DIR/log/slurmd.log
MinJobAge=600
NodeName=$host CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
  /usr/sbin/slurmctld -D -i -f "$SLURM_CONF" > "$SLURM_TEST_DIR/log/slurmctld.out" 2>&1 &
  SLURM_PIDS+=("$!")
  /usr/sbin/slurmd -D -f "$SLURM_CONF" > "$SLURM_TEST_DIR/log/slurmd.out" 2>&1 &
  SLURM_PIDS+=("$!")
  for _ in $(seq 60); do
    if sinfo -h -o "%t" 2>/dev/null | grep -qE "^idle"; then return 0; fi
    sleep 0.5
  done
  echo "the node did not become idle in 30 s: sinfo: $(sinfo -h 2>&1 | head -2);" \
       "slurmctld: $(tail -2 "$SLURM_TEST_DIR/log/slurmctld.log" 2>/dev/null);" \
       "slurmd: $(tail -2 "$SLURM_TEST_DIR/log/slurmd.log" 2>/dev/null)" >&2
  return 3
}

slurm_stop() {
  local p i
  for ((i = ${#SLURM_PIDS[@]} - 1; i >= 0; i--)); do
    p="${SLURM_PIDS[$i]}"
    kill "$p" 2>/dev/null || true
  done
  for p in "${SLURM_PIDS[@]}"; do
    for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$p" 2>/dev/null || true
  done
  SLURM_PIDS=()
}
