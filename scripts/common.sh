# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
# Shared settings for the yade-nsd scripts (sourced, not run).
# Everything a user may override is an environment variable named YADE_NSD_*.

YADE_NSD_ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
YADE_VERSION=2025.2.0
YADE_DEB_VERSION=2025.2.0-1
YADE_TARBALL=yade_${YADE_VERSION}.orig.tar.bz2
YADE_SHA256=42702372251bf5e8f07a364bdf30533a1318947e4db90435b1f89293dc029156
# The Debian suite that carries YADE_DEB_VERSION (the one after bookworm).
YADE_SOURCE_SUITE=trixie

# The YADE configuration this project is pinned to. The cache is keyed by version and these options;
# build-speed options (unity build, no save-temps) do not change the result and are not part of the key.
YADE_CMAKE_OPTIONS="-DCMAKE_BUILD_TYPE=Release -DDISABLE_ALL=ON -DENABLE_OPENMP=ON -DENABLE_LOGGER=ON -DENABLE_MULTI_REAL_HP=OFF -DENABLE_USEFUL_ERRORS=OFF -DPYTHON_VERSION=3.11 -DPYTHON_EXECUTABLE=/usr/bin/python3"
YADE_SPEED_OPTIONS="-DCMAKE_UNITY_BUILD=ON -DDISABLE_SAVE_TEMPS=ON"
# GTS (pack.inGtsSurface, gts surfaces) and VTK (VTKRecorder) by default, as YADE users' scripts expect;
# YADE_NSD_EXTRA_CMAKE_OPTIONS replaces them (set it empty for the minimal YADE; the GUI needs
# "-DENABLE_GTS=ON -DENABLE_VTK=ON -DENABLE_GUI=ON" and qt packages, see docs/install.md).
YADE_DEFAULT_EXTRA_OPTIONS="-DENABLE_GTS=ON -DENABLE_VTK=ON"
YADE_EXTRA_CMAKE_OPTIONS=${YADE_NSD_EXTRA_CMAKE_OPTIONS-$YADE_DEFAULT_EXTRA_OPTIONS}
# The MPI variant (yade.mpy): YADE_NSD_MPI=1 selects a second cached YADE built with -DENABLE_MPI=ON (its own
# cache directory and key, like any extra option) and a second plugin build (build-mpi/) in the checkout;
# it is the minimal YADE plus MPI unless YADE_NSD_EXTRA_CMAKE_OPTIONS adds more.
YADE_NSD_MPI=${YADE_NSD_MPI:-0}
case "$YADE_NSD_MPI" in
    0) ;;
    1) YADE_EXTRA_CMAKE_OPTIONS="-DENABLE_MPI=ON${YADE_NSD_EXTRA_CMAKE_OPTIONS:+ $YADE_NSD_EXTRA_CMAKE_OPTIONS}" ;;
    *) printf '[yade-nsd] error: YADE_NSD_MPI must be 0 or 1, got "%s"\n' "$YADE_NSD_MPI" >&2; exit 1 ;;
esac

# The Debian packages YADE needs at build and run time with these options.
yade_build_deps() {
    local deps="libboost-all-dev libeigen3-dev python3-dev libbz2-dev zlib1g-dev libgmp-dev python3-numpy
python3-mpmath python3-ipython python3-matplotlib python3-pygraphviz python3-xlib python3-sphinx python3-tk
python3-pil python3-scipy python3-pytest cmake make g++ bzip2 xz-utils"
    # YADE's MPI module (yade.mpy) needs MPI and mpi4py
    [ "$YADE_NSD_MPI" = 1 ] && deps="$deps libopenmpi-dev openmpi-bin python3-mpi4py"
    case " $YADE_EXTRA_CMAKE_OPTIONS " in *" -DENABLE_GTS=ON "*) deps="$deps libgts-dev" ;; esac
    case " $YADE_EXTRA_CMAKE_OPTIONS " in *" -DENABLE_VTK=ON "*) deps="$deps libvtk9-dev" ;; esac
    echo $deps
}

YADE_NSD_CACHE=${YADE_NSD_CACHE:-$HOME/.cache/yade-nsd}
# Whether the cache holds a complete YADE for these options (its key file, written last, matches).
yade_cache_ready() { local k=$YADE_CACHE_PREFIX/.yade-nsd-key; [ -f "$k" ] && [ "$(cat "$k")" = "$(yade_cache_key)" ]; }
yade_cache_key() { printf 'yade %s sha256 %s options %s %s\n' "$YADE_VERSION" "$YADE_SHA256" "$YADE_CMAKE_OPTIONS" "$YADE_EXTRA_CMAKE_OPTIONS"; }
if [ -z "$YADE_EXTRA_CMAKE_OPTIONS" ]; then
    YADE_CACHE_PREFIX=$YADE_NSD_CACHE/yade-$YADE_VERSION
else
    YADE_CACHE_PREFIX=$YADE_NSD_CACHE/yade-$YADE_VERSION-$(yade_cache_key | sha256sum | cut -c1-10)
fi

# The configure options a BUILD-INFO records (the "Options:" line, or the cmake command of its "Configure"
# block with its continuation lines), without the install prefix and the speed options, one per line, sorted.
recorded_options() {
    awk '/^Options:/ {print; exit} /^Configure/ {c = 1; next} c && /cmake / {p = 1} p {print; if ($0 !~ /\\$/) exit}' "$1" \
        | grep -o -- '-D[A-Za-z0-9_]*=[^ \\]*' | grep -v -e '^-DCMAKE_INSTALL_PREFIX=' -e '^-DCMAKE_UNITY_BUILD=' -e '^-DDISABLE_SAVE_TEMPS=' \
        | sort -u || true
}
wanted_options() { printf '%s\n' $YADE_CMAKE_OPTIONS $YADE_EXTRA_CMAKE_OPTIONS | sort -u; }

# A user's own YADE: YADE_NSD_YADE_BUILD=<its cmake build directory> (must have been `make install`ed).
# Otherwise the cached YADE is used.
if [ -n "${YADE_NSD_YADE_BUILD:-}" ]; then
    YADE_BUILD_INFO=$YADE_NSD_YADE_BUILD
    YADE_PREFIX_REAL=$(sed -n 's/^CMAKE_INSTALL_PREFIX:PATH=//p' "$YADE_NSD_YADE_BUILD/CMakeCache.txt" 2>/dev/null)
    YADE_SRC=$(sed -n 's/^CMAKE_HOME_DIRECTORY:INTERNAL=//p' "$YADE_NSD_YADE_BUILD/CMakeCache.txt" 2>/dev/null)
else
    YADE_BUILD_INFO=$YADE_CACHE_PREFIX/build-info
    YADE_PREFIX_REAL=$YADE_CACHE_PREFIX
    YADE_SRC=$YADE_CACHE_PREFIX/src
fi
YADE_LIBDIR_REL=lib/x86_64-linux-gnu/yade-$YADE_VERSION

# The plugin build and its shadow YADE prefix live in the checkout (ignored by git).
if [ "$YADE_NSD_MPI" = 1 ]; then YADE_NSD_BUILD=${YADE_NSD_BUILD:-$YADE_NSD_ROOT/build-mpi}; fi
YADE_NSD_BUILD=${YADE_NSD_BUILD:-$YADE_NSD_ROOT/build}
YADE_NSD_SHADOW=$YADE_NSD_BUILD/prefix

# YADE's CMake breaks on pyenv's shims; YADE must run on Debian's /usr/bin/python3.
clean_path() { printf '%s' "$PATH" | tr ':' '\n' | grep -v -e pyenv -e '^$' | paste -sd: -; }
export PATH=$(clean_path)

say() { printf '[yade-nsd] %s\n' "$*" >&2; }
die() { printf '[yade-nsd] error: %s\n' "$*" >&2; exit 1; }
# No silent exit under `set -e`: a failing command that ends a script names itself, its status and line
# (-E: also inside functions and subshells).
set -E
trap 'rc=$?; printf "[yade-nsd] error: \"%s\" failed with status %d (%s, line %d)\n" "$BASH_COMMAND" "$rc" "$(basename "$0")" "$LINENO" >&2' ERR
