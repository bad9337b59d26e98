# A private one-node Slurm cluster on the loopback, for tests and for trying the Slurm path by hand.
# Source this file, then:
#   slurm_cluster_start DIR   munged, slurmctld and slurmd with a generated config; every file (key,
#                             sockets, state, spool, logs, pid files) in DIR, every address 127.0.0.1, free
#                             ports picked at random, so nothing leaves the machine and several clusters can
#                             run side by side. Exports SLURM_CONF. Returns 0 once the node is idle; 1 with
#                             the reason in SLURM_CLUSTER_WHY when a daemon cannot start.
#   slurm_cluster_stop        cancels this cluster's jobs, waits for them, stops the three daemons by their
#                             pids (TERM, then KILL after 5 s). Safe to call twice, or after a failed start.
#   slurm_wait_job ID [S]     waits (at most S seconds, default 300) until every task of job ID has ended;
#                             prints its JobState and ExitCode per task, e.g. "COMPLETED 0:0".
# Needs munge (munged, mungekey), slurmctld, slurmd and slurm-client (scripts/setup installs them).

_slurm_pids=()

_slurm_free_ports() {  # two free TCP ports on 127.0.0.1
  python3 -c '
import socket
ss = [socket.socket() for _ in range(2)]
for s in ss: s.bind(("127.0.0.1", 0))
print(*[s.getsockname()[1] for s in ss])'
}

_slurm_why() {  # _slurm_why DAEMON LOG...: the reason the daemon gave (its last error, else its last line)
  local who="$1" line
  shift
  line=$(cat "$@" 2>/dev/null | grep -iE 'fatal|error' | grep -v 'pmix' | tail -n 1)
  [ -n "$line" ] || line=$(cat "$@" 2>/dev/null | tail -n 1)
  SLURM_CLUSTER_WHY="$who exited: ${line:-no message}"
}

slurm_cluster_start() {
  local d="$1" host user ports cpus mem i
  SLURM_CLUSTER_WHY=""
  mkdir -p "$d/state" "$d/spool" "$d/run"
  chmod 755 "$d" "$d/run"  # munged wants its socket's folder (and every folder above) searchable by all
  host=$(hostname -s) user=$(id -un) cpus=$(nproc)
  mem=$(awk '/MemTotal/ { m = int($2 / 1024 / 2); print (m < 1000 ? m : 1000) }' /proc/meminfo)
  read -r ports < <(_slurm_free_ports)
  set -- $ports
  mungekey --create --keyfile="$d/munge.key" --bits=1024 2>"$d/mungekey.err" || {
    SLURM_CLUSTER_WHY="mungekey: $(tail -n 1 "$d/mungekey.err")"; return 1; }
  chmod 400 "$d/munge.key"
  munged --foreground --socket="$d/run/munge.sock" --key-file="$d/munge.key" --pid-file="$d/run/munged.pid" \
    --seed-file="$d/munged.seed" --log-file="$d/munged.log" >"$d/munged.out" 2>&1 &
  _slurm_pids+=($!)
  for i in $(seq 1 50); do [ -S "$d/run/munge.sock" ] && break; kill -0 "${_slurm_pids[0]}" 2>/dev/null || break; sleep 0.1; done
  if [ ! -S "$d/run/munge.sock" ]; then _slurm_why munged "$d/munged.out" "$d/munged.log"; return 1; fi
  cat >"$d/slurm.conf" <<EOF
# A private one-node cluster: every address is the loopback, every file in $d.
ClusterName=microbed$$
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$1
SlurmdPort=$2
SlurmUser=$user
SlurmdUser=$user
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$d/run/munge.sock
StateSaveLocation=$d/state
SlurmdSpoolDir=$d/spool
SlurmctldPidFile=$d/run/slurmctld.pid
SlurmdPidFile=$d/run/slurmd.pid
SlurmctldLogFile=$d/slurmctld.log
SlurmdLogFile=$d/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/builtin
SchedulerParameters=sched_interval=1
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
MailProg=/bin/true
ReturnToService=2
MinJobAge=600
KillWait=10
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
  export SLURM_CONF="$d/slurm.conf"
  slurmctld -D -f "$SLURM_CONF" >"$d/slurmctld.out" 2>&1 &
  _slurm_pids+=($!)
  slurmd -D -f "$SLURM_CONF" -N "$host" >"$d/slurmd.out" 2>&1 &
  _slurm_pids+=($!)
  for i in $(seq 1 150); do  # up to 30 s
    [ "$(sinfo -h -o '%T' 2>/dev/null)" = idle ] && return 0
    if ! kill -0 "${_slurm_pids[1]}" 2>/dev/null; then _slurm_why slurmctld "$d/slurmctld.log" "$d/slurmctld.out"; return 1; fi
    if ! kill -0 "${_slurm_pids[2]}" 2>/dev/null; then _slurm_why slurmd "$d/slurmd.log" "$d/slurmd.out"; return 1; fi
    sleep 0.2
  done
  SLURM_CLUSTER_WHY="the node did not become idle within 30 s (sinfo: $(sinfo -h -o '%T %E' 2>&1 | head -n 1))"
  return 1
}

slurm_cluster_stop() {
  local pid i
  if [ ${#_slurm_pids[@]} -ge 3 ] && kill -0 "${_slurm_pids[1]}" 2>/dev/null; then
    scancel --user="$(id -un)" 2>/dev/null || true
    for i in $(seq 1 75); do [ -z "$(squeue -h 2>/dev/null)" ] && break; sleep 0.2; done
  fi
  for pid in $(printf '%s\n' "${_slurm_pids[@]}" | tac); do  # slurmd, slurmctld, then munged
    kill -TERM "$pid" 2>/dev/null || continue
    for i in $(seq 1 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$pid" 2>/dev/null || true
    wait "$pid" 2>/dev/null || true
  done
  _slurm_pids=()
}

slurm_wait_job() {
  local id="$1" limit="${2:-300}" t=0 out
  while :; do
    out=$(scontrol show job -o "$id" 2>&1) || { echo "scontrol: $out" >&2; return 1; }
    if ! grep -qE 'JobState=(PENDING|RUNNING|CONFIGURING|COMPLETING|SUSPENDED|REQUEUED|RESIZING)' <<<"$out"; then
      grep -oE 'JobState=[A-Z_]+|ExitCode=[0-9]+:[0-9]+' <<<"$out" | paste -d' ' - - | sed 's/JobState=//; s/ExitCode=//'
      return 0
    fi
    [ "$t" -lt $((limit * 2)) ] || { echo "job $id still running after $limit s" >&2; return 1; }
    sleep 0.5; t=$((t + 1))
  done
}
