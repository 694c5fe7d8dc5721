#!/usr/bin/env bash
# Install what libtrav needs, only when it is missing:
#   - Debian packages (apt-get; as root, or through sudo),
#   - Python packages into .venv/ (numpy, pytest, dask[distributed]), from
#     python/requirements.txt.
# The training environment (.venv-train, with PyTorch) is separate: scripts/train.sh.
# The build toggles come as environment variables (the Makefile passes them):
# WITH_BULLET=0 leaves out Bullet and Eigen, WITH_OSMESA=0 leaves out OSMesa;
# CC=clang adds clang; FUZZ=1 (make fuzz) clang and libclang-rt-14-dev.
set -euo pipefail
cd "$(dirname "$0")/.."
WITH_BULLET=${WITH_BULLET:-1}
WITH_OSMESA=${WITH_OSMESA:-1}

PKGS=(build-essential pkg-config zlib1g-dev libcmocka-dev libgdal-dev
      python3 python3-venv python3-pip
      slurm-wlm munge)  # the Slurm recipe's test (tests/cli/test_slurm.sh, docs/cluster.md)
if [ "$WITH_BULLET" = 1 ]; then PKGS+=(libbullet-dev libeigen3-dev); fi
if [ "$WITH_OSMESA" = 1 ]; then PKGS+=(libosmesa6-dev); fi
# a clang build (make CC=clang: CI's core stage) needs the compiler
case "$(basename "${CC:-cc}")" in clang*) PKGS+=(clang) ;; esac
# the QGIS provider's test (make test-qgis sets QGIS=1): Debian's PyQGIS, which
# brings qgis.core, qgis.analysis and the Processing plugin (python3-qgis-common)
if [ "${QGIS:-0}" = 1 ]; then PKGS+=(python3-qgis); fi
# make fuzz (FUZZ=1): clang and its libFuzzer runtime (tests/fuzz/, docs/fuzzing.md)
if [ "${FUZZ:-0}" = 1 ]; then PKGS+=(clang libclang-rt-14-dev); fi

missing=()
for p in "${PKGS[@]}"; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
        missing+=("$p")
    fi
done
if ((${#missing[@]})); then
    if ! command -v apt-get >/dev/null; then
        echo "deps: missing packages ${missing[*]} and no apt-get; install them by hand" >&2
        exit 1
    fi
    SUDO=""
    if [ "$(id -u)" != 0 ]; then
        if command -v sudo >/dev/null; then SUDO="sudo"; else
            echo "deps: need root (or sudo) to install: ${missing[*]}" >&2; exit 1
        fi
    fi
    echo "deps: installing Debian packages: ${missing[*]}" >&2
    # Wait for another apt or dpkg run (unattended upgrades, a second checkout)
    # instead of failing on its lock.
    LOCK=(-o DPkg::Lock::Timeout=600)
    $SUDO apt-get "${LOCK[@]}" update -qq
    $SUDO env DEBIAN_FRONTEND=noninteractive apt-get "${LOCK[@]}" install -y -qq --no-install-recommends \
        "${missing[@]}" >&2
fi

# Python virtual environment for the ctypes package and its tests.
REQ=python/requirements.txt
STAMP=.venv/.libtrav-stamp
if [ ! -x .venv/bin/python ] || [ ! -f "$STAMP" ] || [ "$REQ" -nt "$STAMP" ]; then
    PYTHON=${PYTHON:-python3}
    echo "deps: preparing .venv ($($PYTHON --version 2>&1))" >&2
    [ -x .venv/bin/python ] || $PYTHON -m venv .venv
    .venv/bin/python -m pip install -q --disable-pip-version-check -r "$REQ" >&2
    touch "$STAMP"
fi
