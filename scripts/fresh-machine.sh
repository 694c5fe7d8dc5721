#!/usr/bin/env bash
# Check the README's two commands on a bare Debian 12 (bookworm), as a user on
# a fresh machine would run them:
#
#   1. debootstrap a minimal Debian 12 root (variant minbase: apt, dpkg, bash,
#      coreutils; no compiler, no make, no git, no Python);
#   2. copy this machine's network set-up into it, and nothing else: apt
#      sources and Acquire settings, CA certificates, pip configuration and the
#      PIP_* / SSL / proxy environment variables, /etc/resolv.conf, /etc/hosts;
#   3. install git and make with apt (a user needs them to clone this
#      repository and to type `make`; everything else is the Makefile's job);
#   4. git clone the repository into /root/libtrav and check out the commit;
#   5. run `make demo`, then `make test`, as root in a chroot (with /proc, /sys
#      and /dev mounted, unmounted on exit), printing each command, its exit
#      code and its wall time.
#
# Exits non-zero when a step or either command fails.  Needs root (debootstrap,
# chroot, mount); installs debootstrap with apt when it is missing.  No display
# is needed, and no network beyond the Debian and PyPI mirrors apt and pip use.
#
#   scripts/fresh-machine.sh [options]
#     --root DIR      build the root in DIR (empty or missing; default: a new
#                     directory under /var/tmp)
#     --keep          keep the root afterwards (it is removed by default);
#                     `chroot DIR bash` then looks around in it
#     --repo PATH|URL the repository to clone (default: the checkout this
#                     script is in)
#     --ref REF       the commit, branch or tag to check out (default: HEAD of
#                     --repo; uncommitted changes are not part of the check)
#     --run CMD       run CMD instead of the README's two commands (repeatable),
#                     e.g. --run 'make WITH_BULLET=0 WITH_OSMESA=0'
#     --mirror URL    Debian mirror for debootstrap (default: the one apt uses
#                     here, from /etc/apt/sources.list.d/debian.sources)
#     --no-cache      debootstrap afresh instead of unpacking the cached bare
#                     root, and do not write the cache
#     --cache-dir DIR where the bare root is cached as a tarball
#                     (default /var/cache/libtrav-fresh-machine; a tarball
#                     older than 7 days is rebuilt)
set -euo pipefail
{ # Bash reads a script as it runs it: the braces make it read all of this one
  # first, so that a checkout changing under a long run cannot change the run.

SRC=$(cd "$(dirname "$0")/.." && pwd)
SUITE=bookworm
REPO=$SRC
REF=
ROOT=
KEEP=0
CACHE=1
CACHE_DIR=${FRESH_MACHINE_CACHE:-/var/cache/libtrav-fresh-machine}
MIRROR=
RUNS=()

usage() { sed -n '2,/^set -euo/p' "$0" | sed -e '$d' -e 's/^# \{0,1\}//'; }
die() { echo "fresh-machine: $*" >&2; exit 1; }

while (($#)); do
    case $1 in
        --root) ROOT=${2:?--root needs a directory}; shift 2 ;;
        --keep) KEEP=1; shift ;;
        --repo) REPO=${2:?--repo needs a path or URL}; shift 2 ;;
        --ref) REF=${2:?--ref needs a commit, branch or tag}; shift 2 ;;
        --run) RUNS+=("${2:?--run needs a command}"); shift 2 ;;
        --mirror) MIRROR=${2:?--mirror needs a URL}; shift 2 ;;
        --no-cache) CACHE=0; shift ;;
        --cache-dir) CACHE_DIR=${2:?--cache-dir needs a directory}; shift 2 ;;
        -h|--help) usage; exit 0 ;;
        *) usage >&2; echo >&2; die "unknown option '$1'" ;;
    esac
done
((${#RUNS[@]})) || RUNS=("make demo" "make test")

[ "$(id -u)" = 0 ] || die "needs root (debootstrap, chroot and mount); run it with sudo"

# ---------------------------------------------------------------- timing
STEP_NAMES=(); STEP_RCS=(); STEP_SECS=(); SUMMARY_DONE=0
now() { date +%s.%N; }
secs() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.1f", b - a }'; }
summary() {
    SUMMARY_DONE=1
    ((${#STEP_NAMES[@]})) || return 0
    echo
    echo "fresh-machine: summary (Debian $SUITE, $(nproc) cores)"
    local i
    for i in "${!STEP_NAMES[@]}"; do
        printf '  %-48s exit %-3s %8s s\n' "${STEP_NAMES[$i]}" "${STEP_RCS[$i]}" "${STEP_SECS[$i]}"
    done
}
# step NAME COMMAND...: run (in a subshell, with set -e in force), print the
# exit code and the wall time, record them.
step() {
    local name=$1; shift
    echo
    echo "==> $name"
    local t0 rc; t0=$(now)
    set +e
    ( set -e; "$@" )
    rc=$?
    set -e
    local s; s=$(secs "$t0" "$(now)")
    echo "<== $name: exit $rc, $s s"
    STEP_NAMES+=("$name"); STEP_RCS+=("$rc"); STEP_SECS+=("$s")
    return "$rc"
}

# ---------------------------------------------------------------- the root
CREATED_ROOT=0
if [ -z "$ROOT" ]; then
    ROOT=$(mktemp -d /var/tmp/libtrav-fresh.XXXXXX)
    CREATED_ROOT=1
else
    if [ -e "$ROOT" ] && [ -n "$(ls -A "$ROOT" 2>/dev/null)" ]; then
        die "--root $ROOT is not empty (give an empty or new directory)"
    fi
    [ -e "$ROOT" ] || CREATED_ROOT=1
    mkdir -p "$ROOT"
fi
ROOT=$(cd "$ROOT" && pwd)
[ "$ROOT" != / ] || die "--root / is not a root to build"

MOUNTS=()   # mount points inside the root, in the order they were mounted
mounts_under_root() { awk -v r="$ROOT" '$5 == r || index($5, r "/") == 1 { print $5 }' /proc/self/mountinfo; }
unmount_all() {
    local i
    for ((i = ${#MOUNTS[@]} - 1; i >= 0; i--)); do
        umount -R "${MOUNTS[$i]}" 2>/dev/null || umount -R -l "${MOUNTS[$i]}" 2>/dev/null || true
    done
    MOUNTS=()
}
cleanup() {
    local rc=$?
    trap - EXIT INT TERM
    ((SUMMARY_DONE)) || summary
    unmount_all
    if [ -n "$(mounts_under_root)" ]; then
        echo "fresh-machine: still mounted under $ROOT, leaving it in place:" >&2
        mounts_under_root >&2
    elif ((KEEP)); then
        echo "fresh-machine: kept the root in $ROOT (chroot $ROOT bash)"
    elif [ -n "$ROOT" ] && [ "$ROOT" != / ]; then
        # --one-file-system: never into a mount point that is somehow still there.
        if ((CREATED_ROOT)); then
            rm -rf --one-file-system "$ROOT"
        else
            find "$ROOT" -mindepth 1 -maxdepth 1 -exec rm -rf --one-file-system {} +
        fi
    fi
    exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

# bind SRC DEST [ro]: bind-mount a host path into the root.
bind() {
    local dest=$ROOT$2
    if [ -d "$1" ]; then mkdir -p "$dest"; else mkdir -p "$(dirname "$dest")"; touch "$dest"; fi
    mount --rbind "$1" "$dest"
    MOUNTS+=("$dest")
    mount --make-rslave "$dest"
    if [ "${3:-}" = ro ]; then mount -o remount,bind,ro "$dest"; fi
}
mount_system() {
    mkdir -p "$ROOT/proc" "$ROOT/sys" "$ROOT/dev"
    if mount -t proc proc "$ROOT/proc" 2>/dev/null; then MOUNTS+=("$ROOT/proc"); else bind /proc /proc; fi
    bind /sys /sys
    bind /dev /dev
}

# ---------------------------------------------------------------- debootstrap
ARCH=$(dpkg --print-architecture)
if [ -z "$MIRROR" ]; then
    # The first URIs of a stanza for the suite itself (not -security).
    MIRROR=$(awk -v s="$SUITE" '
        FNR == 1 { u = ""; ok = 0 }
        /^[[:space:]]*$/ { if (u != "" && ok) { print u; exit } u = ""; ok = 0; next }
        tolower($1) == "uris:" { u = $2 }
        tolower($1) == "suites:" { for (i = 2; i <= NF; i++) if ($i == s) ok = 1 }
        END { if (u != "" && ok) print u }' /etc/apt/sources.list.d/*.sources 2>/dev/null | head -n1)
fi
if [ -z "$MIRROR" ] && [ -f /etc/apt/sources.list ]; then
    MIRROR=$(awk -v s="$SUITE" '$1 == "deb" && $0 ~ " " s " " { for (i = 2; i <= NF; i++) if ($i ~ /^[a-z]+:\/\//) { print $i; exit } }' \
        /etc/apt/sources.list | head -n1)
fi
MIRROR=${MIRROR:-http://deb.debian.org/debian}

ensure_debootstrap() {
    command -v debootstrap >/dev/null && return 0
    echo "fresh-machine: installing debootstrap (apt-get)"
    local lock=(-o DPkg::Lock::Timeout=600)
    DEBIAN_FRONTEND=noninteractive apt-get "${lock[@]}" install -y -qq debootstrap >/dev/null ||
        { apt-get "${lock[@]}" update -qq &&
          DEBIAN_FRONTEND=noninteractive apt-get "${lock[@]}" install -y -qq debootstrap >/dev/null; }
}
run_debootstrap() {
    local keyring=()
    if [ -f /usr/share/keyrings/debian-archive-keyring.gpg ]; then
        keyring=(--keyring=/usr/share/keyrings/debian-archive-keyring.gpg)
    fi
    echo "debootstrap --variant=minbase $SUITE $ROOT $MIRROR"
    debootstrap --variant=minbase "${keyring[@]}" "$SUITE" "$ROOT" "$MIRROR" > "$ROOT.debootstrap.log" 2>&1 ||
        { tail -n 30 "$ROOT.debootstrap.log" >&2; rm -f "$ROOT.debootstrap.log"; return 1; }
    rm -f "$ROOT.debootstrap.log"
    # A bare root is what a fresh machine is: nothing else goes in before the cache.
    if ((CACHE)); then
        mkdir -p "$CACHE_DIR"
        tar -C "$ROOT" --numeric-owner -czf "$TARBALL.tmp.$$" . && mv -f "$TARBALL.tmp.$$" "$TARBALL" ||
            { rm -f "$TARBALL.tmp.$$"; echo "fresh-machine: could not write the cache $TARBALL" >&2; }
    fi
}
unpack_cached() {
    echo "unpacking $TARBALL ($(du -h "$TARBALL" | cut -f1), $(( ($(date +%s) - $(stat -c %Y "$TARBALL")) / 86400 )) days old)"
    tar -C "$ROOT" --numeric-owner -xzf "$TARBALL"
}

TARBALL=$CACHE_DIR/debian-$SUITE-minbase-$ARCH.tar.gz
echo "fresh-machine: root $ROOT, Debian $SUITE ($ARCH) from $MIRROR"
if ((CACHE)) && [ -n "$(find "$TARBALL" -maxdepth 0 -mtime -7 2>/dev/null)" ]; then
    step "bare Debian $SUITE root (cached debootstrap)" unpack_cached
else
    ensure_debootstrap || die "cannot install debootstrap"
    step "bare Debian $SUITE root (debootstrap minbase)" run_debootstrap
fi
chmod 755 "$ROOT"   # it is / inside: mktemp's 0700 would lock out every other user (apt's _apt)

# ---------------------------------------------------------------- network set-up
# copy FILE...: copy host files to the same paths in the root (missing ones are skipped).
copy() {
    local f
    for f in "$@"; do
        if [ -f "$f" ]; then mkdir -p "$ROOT$(dirname "$f")"; cp -L "$f" "$ROOT$f"; fi
    done
}
copy_network_setup() {
    local f
    # DNS and hosts.
    copy /etc/resolv.conf /etc/hosts
    # apt: this machine's sources replace debootstrap's, and the Acquire
    # settings (proxies, validity checks) and keys they need come along.
    rm -f "$ROOT/etc/apt/sources.list"
    copy /etc/apt/sources.list /etc/apt/sources.list.d/*.sources /etc/apt/sources.list.d/*.list
    for f in /etc/apt/apt.conf /etc/apt/apt.conf.d/*; do
        if [ -f "$f" ] && grep -qiE '^[[:space:]]*Acquire' "$f"; then copy "$f"; fi
    done
    copy /etc/apt/auth.conf /etc/apt/auth.conf.d/* /etc/apt/keyrings/* /etc/apt/trusted.gpg.d/*
    # CA certificates: the bundle and its directory, and the local CAs, so
    # that the bundle keeps them when the ca-certificates package rebuilds it.
    if [ -d /etc/ssl/certs ]; then
        mkdir -p "$ROOT/etc/ssl/certs"
        cp -rL /etc/ssl/certs/. "$ROOT/etc/ssl/certs/" 2>/dev/null || true
    fi
    if [ -d /usr/local/share/ca-certificates ]; then
        mkdir -p "$ROOT/usr/local/share/ca-certificates"
        cp -rL /usr/local/share/ca-certificates/. "$ROOT/usr/local/share/ca-certificates/"
    fi
    # pip.
    copy /etc/pip.conf /etc/xdg/pip/pip.conf
    # Nothing may start services from inside the chroot.
    printf '#!/bin/sh\nexit 101\n' > "$ROOT/usr/sbin/policy-rc.d"
    chmod 755 "$ROOT/usr/sbin/policy-rc.d"
}
step "copy this machine's network set-up" copy_network_setup

# The environment inside: a root login's, plus the network variables.
CHROOT_ENV=(HOME=/root USER=root LOGNAME=root SHELL=/bin/bash TERM=dumb
            PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin)
while IFS='=' read -r name _; do
    case $name in
        PIP_FIND_LINKS) ;;   # below: only when the directory is there
        PIP_*|SSL_CERT_FILE|SSL_CERT_DIR|REQUESTS_CA_BUNDLE|CURL_CA_BUNDLE|GIT_SSL_CAINFO|\
        http_proxy|https_proxy|no_proxy|all_proxy|HTTP_PROXY|HTTPS_PROXY|NO_PROXY|ALL_PROXY)
            CHROOT_ENV+=("$name=${!name}") ;;
    esac
done < <(env)
mount_system
if [ -n "${PIP_FIND_LINKS:-}" ] && [ -d "$PIP_FIND_LINKS" ]; then
    bind "$PIP_FIND_LINKS" "$PIP_FIND_LINKS" ro
    CHROOT_ENV+=("PIP_FIND_LINKS=$PIP_FIND_LINKS")
fi
CHROOT=$(command -v chroot)
# in_root COMMAND: run a shell command in the root, as root, in a clean environment.
in_root() { env -i "${CHROOT_ENV[@]}" "$CHROOT" "$ROOT" /bin/bash -c "$1" < /dev/null; }

# ---------------------------------------------------------------- git, make, clone
step "apt-get install git make (to clone and run)" in_root \
    'set -e; apt-get update -qq
     DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends git make >/dev/null
     echo "$(git --version), $(make --version | head -n1)"'

if [ -d "$REPO" ]; then
    REPO=$(cd "$REPO" && pwd)
    SHA=$(git -C "$REPO" rev-parse --verify "${REF:-HEAD}^{commit}") || die "no commit '${REF:-HEAD}' in $REPO"
    if [ -z "$REF" ] && [ -n "$(git -C "$REPO" status --porcelain --untracked-files=no 2>/dev/null)" ]; then
        echo "fresh-machine: note: $REPO has uncommitted changes; the check uses HEAD ($SHA)"
    fi
    bind "$REPO" /mnt/libtrav-src ro
    step "git clone $REPO ($(git -C "$REPO" log -1 --format='%h %s' "$SHA" | cut -c1-50))" in_root \
        "set -e; git -c safe.directory='*' clone -q --no-hardlinks /mnt/libtrav-src /root/libtrav
         cd /root/libtrav; git -c advice.detachedHead=false checkout -q --detach $SHA; git log -1 --format='%H %s'"
    umount -R "$ROOT/mnt/libtrav-src" || true   # the user has no such thing
else
    step "git clone $REPO${REF:+ ($REF)}" in_root \
        "set -e; git clone -q '$REPO' /root/libtrav; cd /root/libtrav
         ${REF:+git -c advice.detachedHead=false checkout -q --detach '$REF' || git -c advice.detachedHead=false checkout -q --detach 'origin/$REF'}
         git log -1 --format='%H %s'"
fi

# ---------------------------------------------------------------- the commands
failed=0
for cmd in "${RUNS[@]}"; do
    step "$cmd" in_root "cd /root/libtrav && $cmd" || failed=1
done
summary
if ((failed)); then
    echo "fresh-machine: FAILED on a bare Debian $SUITE" >&2
    exit 1
fi
echo "fresh-machine: the commands pass on a bare Debian $SUITE"
exit 0
}
