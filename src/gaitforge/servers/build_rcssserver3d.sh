#!/usr/bin/env bash
# Build SimSpark 0.3.2 + rcssserver3d 0.7.3 headless into a cache folder outside the clone.
#
#   build_rcssserver3d.sh [SOURCE]        (or RCSS_SOURCE=SOURCE build_rcssserver3d.sh)
#
# SOURCE: a tarball (.tar.gz/.tgz/.tar.xz/.tar) or a folder (a SimSpark checkout) holding
# spark/ and rcssserver3d/. Default: the vendored ../shared/vendor/simspark-spl-*.tar.gz
# beside the clone. The build goes to
#   ${GAITFORGE_CACHE:-~/.cache/gaitforge}/rcssserver3d/<first 16 hex of the source's sha256>/
# with the installed server under install/ (install/bin/rcssserver3d), the full log in
# build.log, and a stamp file .built-stamp written last; a finished build with the same
# source hash and recipe version is reused, so a second run returns at once.
#
# What the recipe changes in its private copy of the source (the original is never touched):
#   - Qt left out: spark/plugin/{inputqt,openglsysqt}, rcssserver3d/{guiplugin,sparkgui};
#     -DBUILD_CARBON=OFF (no Carbon GUI).
#   - Sockets bind to $SPARK_BIND_ADDRESS, default 127.0.0.1 (upstream: all interfaces),
#     patched in spark/lib/oxygen/simulationserver/netcontrol.cpp.
#   - Install RPATH to install/lib/simspark and install/lib/rcssserver3d: no LD_LIBRARY_PATH.
# Debian packages: installed with apt-get when run as root, otherwise listed and the build stops.
# Jobs: make -j${RCSS_JOBS:-2}. Exit status 0 when the server is built (or was already), 1 otherwise.
set -euo pipefail

# Bump when the recipe (patches, flags) changes: a stamp from another recipe is not reused.
RECIPE_VERSION=1
PACKAGES=(build-essential cmake pkg-config ruby ruby-dev libode-dev libboost-thread-dev
  libboost-regex-dev libboost-system-dev libboost-filesystem-dev libfreetype-dev libsdl1.2-dev
  libdevil-dev libglu1-mesa-dev freeglut3-dev)

say() { echo "rcssserver3d: $*"; }
die() { echo "rcssserver3d: build failed: $*" >&2; exit 1; }

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
source_arg="${1:-${RCSS_SOURCE:-}}"
if [ -z "$source_arg" ]; then
  # src/gaitforge/servers -> the clone's root -> ../shared/vendor
  for candidate in "$here"/../../../../shared/vendor/simspark-spl-*.tar.gz; do
    [ -f "$candidate" ] && source_arg="$candidate" && break
  done
  [ -n "$source_arg" ] || die "no source: ../shared/vendor/simspark-spl-*.tar.gz is absent; name a SimSpark tarball or checkout: make rcssserver3d RCSS_SOURCE=PATH"
fi
[ -e "$source_arg" ] || die "RCSS_SOURCE '$source_arg' does not exist"
source_path="$(cd "$(dirname "$source_arg")" && pwd)/$(basename "$source_arg")"

# --- the source's hash: the file's bytes, or for a folder every file's path and bytes (not .git)
if [ -f "$source_path" ]; then
  hash="$(sha256sum "$source_path" | cut -c1-64)"
elif [ -d "$source_path" ]; then
  hash="$(cd "$source_path" && find . -path ./.git -prune -o -type f -print0 | LC_ALL=C sort -z \
          | xargs -0 sha256sum | sha256sum | cut -c1-64)"
else
  die "RCSS_SOURCE '$source_path' is neither a file nor a folder"
fi
cache="${GAITFORGE_CACHE:-$HOME/.cache/gaitforge}"
root="$cache/rcssserver3d/${hash:0:16}"
prefix="$root/install"
stamp="$root/.built-stamp"
log="$root/build.log"

if [ -f "$stamp" ] && grep -qx "recipe=$RECIPE_VERSION" "$stamp" && [ -x "$prefix/bin/rcssserver3d" ]; then
  say "already built: $prefix/bin/rcssserver3d (source sha256 ${hash:0:16}; remove $root to rebuild)"
  exit 0
fi

# --- Debian packages
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  if ! command -v dpkg-query >/dev/null 2>&1; then
    say "note: no dpkg here; assuming these are provided: ${PACKAGES[*]}"
  elif [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
    say "installing Debian packages: ${missing[*]}"
    export DEBIAN_FRONTEND=noninteractive
    # Another apt-get (make's gl-libs or chromium, run beside this one) may hold dpkg's lock: wait for it.
    apt_get() { apt-get -o DPkg::Lock::Timeout=600 "$@"; }
    apt_get install -y -q --no-install-recommends "${missing[@]}" >/dev/null 2>&1 || {
      apt_get update -q >/dev/null 2>&1 && apt_get install -y -q --no-install-recommends "${missing[@]}" >/dev/null
    } || die "apt-get could not install: ${missing[*]}"
  else
    die "missing Debian packages (install them as root): apt-get install ${missing[*]}"
  fi
fi

# --- a fresh private copy of the source
mkdir -p "$root"
rm -rf "$root/src" "$root/build-spark" "$root/build-rcssserver3d" "$prefix" "$stamp"
mkdir -p "$root/src"
: >"$log"
say "building from $source_path (sha256 ${hash:0:16}) into $root; log: $log"
start=$(date +%s)
if [ -f "$source_path" ]; then
  tar -xf "$source_path" -C "$root/src" || die "cannot unpack $source_path"
else
  (cd "$source_path" && tar --exclude=./.git -cf - .) | tar -xf - -C "$root/src"
fi
# The tarball holds one top folder; a checkout holds spark/ and rcssserver3d/ directly.
top="$(dirname "$(find "$root/src" -maxdepth 3 -type f -path '*/spark/CMakeLists.txt' | head -1)")"
top="$(dirname "$top")"
[ -f "$top/spark/CMakeLists.txt" ] && [ -f "$top/rcssserver3d/CMakeLists.txt" ] \
  || die "$source_path holds no spark/ and rcssserver3d/ folders with CMakeLists.txt"

fail() {  # the reason, the log's tail, the reason again (the last line is the one people read)
  echo "rcssserver3d: build failed: $1" >&2
  echo "---- last 40 lines of $log" >&2
  tail -n 40 "$log" >&2
  die "$1 (full log: $log)"
}

# --- patches (in the copy)
for f in spark/plugin/CMakeLists.txt rcssserver3d/CMakeLists.txt spark/CMakeLists.txt \
         spark/lib/oxygen/simulationserver/netcontrol.cpp; do
  [ -f "$top/$f" ] || fail "the source has no $f to patch (not SimSpark 0.3.x?)"
done
sed -i -E '/add_subdirectory\((inputqt|openglsysqt)\)/d' "$top/spark/plugin/CMakeLists.txt"
sed -i -E '/add_subdirectory\((guiplugin|sparkgui)\)/d' "$top/rcssserver3d/CMakeLists.txt"
sed -i -E 's/^find_package\(Qt4 .*$/# Qt left out by gaitforge (headless build)/' \
  "$top/spark/CMakeLists.txt" "$top/rcssserver3d/CMakeLists.txt"
net="$top/spark/lib/oxygen/simulationserver/netcontrol.cpp"
grep -q 'mLocalAddr  = Addr(INADDR_ANY, INADDR_ANY);' "$net" || fail "netcontrol.cpp has no INADDR_ANY bind to patch"
python3 - "$net" <<'PY' || fail "cannot patch netcontrol.cpp"
import sys
path = sys.argv[1]
text = open(path).read()
text = text.replace("#include <cerrno>\n", "#include <cerrno>\n#include <cstdlib>\n", 1)
text = text.replace(
    "    mLocalAddr  = Addr(INADDR_ANY, INADDR_ANY);\n",
    "    // gaitforge: bind to SPARK_BIND_ADDRESS (default loopback only) instead of all interfaces.\n"
    "    const char* bindAddress = std::getenv(\"SPARK_BIND_ADDRESS\");\n"
    "    std::string bindHost = (bindAddress && *bindAddress) ? bindAddress : \"127.0.0.1\";\n"
    "    try { mLocalAddr = Addr(0, bindHost); }\n"
    "    catch (...) { mLocalAddr = Addr(0, std::string(\"127.0.0.1\")); }\n",
    1,
)
open(path, "w").write(text)
PY
grep -q SPARK_BIND_ADDRESS "$net" || fail "netcontrol.cpp patch did not apply"

rpath="$prefix/lib/simspark;$prefix/lib/rcssserver3d"
common=(-DCMAKE_BUILD_TYPE=Release "-DCMAKE_INSTALL_PREFIX=$prefix" "-DCMAKE_INSTALL_RPATH=$rpath"
  -DCMAKE_INSTALL_RPATH_USE_LINK_PATH=ON -DCMAKE_POLICY_VERSION_MINIMUM=3.5 -Wno-dev)
jobs="${RCSS_JOBS:-2}"

step() {  # step NAME command...
  local name="$1"; shift
  echo "==== $name: $*" >>"$log"
  "$@" >>"$log" 2>&1 || fail "$name failed"
}
say "spark: configure, make -j$jobs, install"
mkdir -p "$root/build-spark" "$root/build-rcssserver3d"
step "spark cmake" cmake -S "$top/spark" -B "$root/build-spark" "${common[@]}" -DBUILD_CARBON=OFF
step "spark make" make -C "$root/build-spark" -j"$jobs"
step "spark install" make -C "$root/build-spark" install
say "rcssserver3d: configure, make -j$jobs, install"
step "rcssserver3d cmake" env SPARK_DIR="$prefix" cmake -S "$top/rcssserver3d" -B "$root/build-rcssserver3d" \
  "${common[@]}" "-DCMAKE_PREFIX_PATH=$prefix"
step "rcssserver3d make" make -C "$root/build-rcssserver3d" -j"$jobs"
step "rcssserver3d install" make -C "$root/build-rcssserver3d" install
[ -x "$prefix/bin/rcssserver3d" ] || fail "the install holds no bin/rcssserver3d"
# The binary must find its libraries without LD_LIBRARY_PATH (install RPATH).
if ldd "$prefix/bin/rcssserver3d" | grep -q "not found"; then
  ldd "$prefix/bin/rcssserver3d" >>"$log" 2>&1 || true
  fail "bin/rcssserver3d has unresolved libraries (RPATH)"
fi

secs=$(( $(date +%s) - start ))
# Keep the installed tree only: the build folders and the source copy are ~1 GB of objects.
if [ "${RCSS_KEEP_BUILD:-0}" != 1 ]; then rm -rf "$root/src" "$root/build-spark" "$root/build-rcssserver3d"; fi
disk="$(du -sh "$root" | cut -f1)"
{
  echo "recipe=$RECIPE_VERSION"
  echo "source=$source_path"
  echo "sha256=$hash"
  echo "build_seconds=$secs"
  echo "jobs=$jobs"
  echo "disk=$disk"
  echo "date=$(date -u +%Y-%m-%dT%H:%M:%SZ)"
} >"$stamp.tmp"
mv "$stamp.tmp" "$stamp"
# Stable pointer for the launcher: the last finished build.
ln -sfn "${hash:0:16}" "$cache/rcssserver3d/current"
say "built in ${secs} s, ${disk} on disk: $prefix/bin/rcssserver3d"
