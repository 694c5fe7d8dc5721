#!/usr/bin/env bash
# A throwaway one-machine Slurm cluster (munged + slurmctld + slurmd), to try
# trav-slurm (or test it: tests/cli/test_slurm.sh) without a real cluster.
#
#   scripts/slurm/local-cluster.sh start DIR   start it; prints the slurm.conf
#                                             path: export SLURM_CONF=<that>
#   scripts/slurm/local-cluster.sh stop DIR    stop the daemons it started
#
# Everything lives in DIR (the config, the munge key and socket, the state,
# spool and logs); nothing is read from or written to /etc/slurm or
# /etc/munge, and systemd is not used: the daemons are started directly (in
# the foreground, -D, in the background of this script) and stopped by the
# process ids recorded in DIR.  The configuration needs no cgroups and no
# systemd, so it runs in a plain chroot or container: proctrack/linuxproc,
# task/none, no accounting, SlurmUser=root, one node (this machine, all its
# CPUs), one partition; ports picked at random among the free ones.
# Needs root (slurmd starts jobs as their user) and Debian's slurm-wlm
# (slurmctld, slurmd, sbatch) and munge.
# Exit status: 0 ok; 3 the cluster cannot start here (the reason on stderr,
# and the daemons' logs when one of them failed); 2 bad command line.
set -euo pipefail

die3() { echo "local-cluster: cannot start Slurm: $*" >&2; exit 3; }
(($# == 2)) || { sed -n '2,/^set -euo/p' "$0" | sed -e '$d' -e 's/^# \{0,1\}//' >&2; exit 2; }
ACTION=$1 DIR=$2

stop() {
    local d=$1 f pid n
    for f in slurmd slurmctld munged; do
        [ -f "$d/run/$f.pid" ] || continue
        pid=$(cat "$d/run/$f.pid")
        # only a process this script started: its command line names DIR
        if [ -r "/proc/$pid/cmdline" ] && tr '\0' ' ' <"/proc/$pid/cmdline" | grep -F -- "$d" >/dev/null; then
            kill "$pid" 2>/dev/null || true
            for ((n = 0; n < 100; n++)); do [ -d "/proc/$pid" ] || break; sleep 0.1; done
            [ -d "/proc/$pid" ] && kill -9 "$pid" 2>/dev/null
        fi
        rm -f "$d/run/$f.pid"
    done
    return 0
}

case $ACTION in
    stop) [ -d "$DIR" ] && stop "$(cd "$DIR" && pwd)"; exit 0 ;;
    start) ;;
    *) echo "local-cluster: unknown action '$ACTION' (start, stop)" >&2; exit 2 ;;
esac

[ "$(id -u)" = 0 ] || die3 "needs root (slurmd starts the jobs as their user; SlurmUser=root)"
for b in munged munge slurmctld slurmd sbatch sinfo; do
    PATH=$PATH:/usr/sbin:/sbin command -v "$b" >/dev/null ||
        die3 "$b not found (apt-get install slurm-wlm munge; scripts/deps.sh does)"
done
export PATH=$PATH:/usr/sbin:/sbin
mkdir -p "$DIR"
DIR=$(cd "$DIR" && pwd)
# munged insists on a socket directory that all may enter and no one else may write
chmod 755 "$DIR"
d=$DIR
while [ "$d" != / ]; do
    [ "$(stat -c %A "$d" | cut -c10)" != - ] ||
        die3 "munged needs every directory above its socket open to all (chmod o+x $d)"
    d=$(dirname "$d")
done
mkdir -p "$DIR/run" "$DIR/state" "$DIR/spool" "$DIR/log"
chmod 755 "$DIR/run"
trap 'stop "$DIR"' ERR

# munge: a fresh key, a private socket
head -c 1024 /dev/urandom >"$DIR/munge.key"
chmod 400 "$DIR/munge.key"
SOCK=$DIR/run/munge.sock
munged -F --key-file="$DIR/munge.key" --socket="$SOCK" --pid-file="$DIR/run/munged.pid.d" \
    --seed-file="$DIR/run/munged.seed" --log-file="$DIR/log/munged.log" \
    </dev/null >"$DIR/log/munged.out" 2>&1 &
echo $! >"$DIR/run/munged.pid"
for ((n = 0; n < 50; n++)); do [ -S "$SOCK" ] && break; sleep 0.1; done
if ! munge -S "$SOCK" -n </dev/null 2>/dev/null | unmunge -S "$SOCK" >/dev/null 2>&1; then
    sed 's/^/  munged: /' "$DIR/log/munged.out" >&2 || true
    stop "$DIR"; die3 "munged did not start (log above)"
fi

# two free TCP ports (none listening on them now)
port_free() { ! awk -v p="$(printf ':%04X' "$1")" 'NR > 1 && substr($2, length($2) - 4) == p { f = 1 } END { exit !f }' /proc/net/tcp /proc/net/tcp6 2>/dev/null; }
pick_port() { local p; while :; do p=$((20000 + RANDOM % 30000)); port_free "$p" && port_free $((p + 1)) && { echo "$p"; return; }; done; }
P=$(pick_port)
HOST=$(uname -n); HOST=${HOST%%.*}
CPUS=$(nproc)
MEM=$(awk '/^MemTotal:/ { printf "%d", $2 / 1024 * 0.9 }' /proc/meminfo)
CONF=$DIR/slurm.conf
cat >"$CONF" <<CONF
# written by scripts/slurm/local-cluster.sh: one node, no cgroups, no systemd
ClusterName=travlocal
SlurmctldHost=$HOST(127.0.0.1)
SlurmUser=root
SlurmdUser=root
SlurmctldPort=$P
SlurmdPort=$((P + 1))
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$SOCK
StateSaveLocation=$DIR/state
SlurmdSpoolDir=$DIR/spool
SlurmctldPidFile=$DIR/run/slurmctld.pid.d
SlurmdPidFile=$DIR/run/slurmd.pid.d
SlurmctldLogFile=$DIR/log/slurmctld.log
SlurmdLogFile=$DIR/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SwitchType=switch/none
MailProg=/bin/true
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
ReturnToService=2
SlurmdTimeout=60
InactiveLimit=0
KillWait=5
MinJobAge=600
NodeName=$HOST NodeAddr=127.0.0.1 CPUs=$CPUS RealMemory=$MEM State=UNKNOWN
PartitionName=local Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$CONF
slurmctld -D -i -f "$CONF" </dev/null >"$DIR/log/slurmctld.out" 2>&1 &
echo $! >"$DIR/run/slurmctld.pid"
slurmd -D -f "$CONF" </dev/null >"$DIR/log/slurmd.out" 2>&1 &
echo $! >"$DIR/run/slurmd.pid"
for ((n = 0; n < 150; n++)); do
    state=$(sinfo -h -N -o %T 2>/dev/null || true)
    case $state in idle*|mixed*|allocated*) break ;; esac
    for f in slurmctld slurmd; do
        if [ ! -d "/proc/$(cat "$DIR/run/$f.pid")" ]; then
            tail -n 15 "$DIR/log/$f.out" "$DIR/log/$f.log" 2>/dev/null | sed "s/^/  $f: /" >&2
            stop "$DIR"; die3 "$f exited (its log above)"
        fi
    done
    sleep 0.2
done
case $state in
    idle*|mixed*|allocated*) ;;
    *) tail -n 15 "$DIR/log/slurmctld.log" "$DIR/log/slurmd.log" 2>/dev/null | sed 's/^/  /' >&2
       stop "$DIR"; die3 "the node did not come up within 30 s (state '${state:-none}'; logs above)" ;;
esac
echo "$CONF"
