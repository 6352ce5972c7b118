#!/bin/bash
# The Debian packages (issue 32), as a cell machine gets them: build them with CPack from this
# build; check their metadata (name, version, architecture, Depends computed from the programs:
# the DDS, protobuf and spdlog runtime libraries, no -dev package) and lintian (no error);
# install pkm-cell with dpkg into a temporary root; run the main job from that root's programs
# alone, the source and build trees hidden (a private mount namespace): the same RMSE_T as the
# build tree's run, to the last digit; make the three-host bundles with that root's pkmctl: their
# units name the installed programs, install.sh installs host a's bundle into the root (it checks
# the package's version in the root's dpkg database first), and the units pass
# `systemd-analyze verify` against that root.
#   debian_package_test.sh BUILD_DIR SOURCE_DIR PKMCTL DOMAIN
set -euo pipefail
build=$1 source=$2 pkmctl=$3 domain=$4
work=$(mktemp -d "${TMPDIR:-/tmp}/debian-XXXXXX")
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
version=$(sed -n 's/^CMAKE_PROJECT_VERSION:STATIC=//p' "$build/CMakeCache.txt")
arch=$(dpkg --print-architecture)

# 1. The packages.
start=$(date +%s)
cpack -G DEB --config "$build/CPackConfig.cmake" -B "$work/pkg" > "$work/cpack.log" 2>&1 ||
  fail "cpack: $(tail -20 "$work/cpack.log")"
deb=$work/pkg/pkm-cell_${version}_${arch}.deb dev=$work/pkg/pkm-cell-dev_${version}_${arch}.deb
[ -f "$deb" ] && [ -f "$dev" ] || fail "expected $deb and $dev: $(ls "$work/pkg")"
echo "[figure] packages built in $(($(date +%s) - start)) s: $(du -h "$deb" | cut -f1) pkm-cell, $(du -h "$dev" | cut -f1) pkm-cell-dev"

# 2. Their metadata.
field() { dpkg-deb -f "$1" "$2"; }
[ "$(field "$deb" Package)" = pkm-cell ] || fail "Package: $(field "$deb" Package)"
[ "$(field "$deb" Version)" = "$version" ] || fail "Version: $(field "$deb" Version), project $version"
[ "$(field "$deb" Architecture)" = "$arch" ] || fail "Architecture: $(field "$deb" Architecture)"
depends=$(field "$deb" Depends)
echo "[figure] pkm-cell Depends: $depends"
for library in libfastrtps libfastcdr libddsc libprotobuf libspdlog libssl3; do
  grep -q "\b$library" <<<"$depends" || fail "Depends lacks $library: $depends"
done
! grep -q -- "-dev\b" <<<"$depends" || fail "Depends names a -dev package: $depends"
grep -q "pkm-cell (= $version)" <<<"$(field "$dev" Depends)" ||
  fail "pkm-cell-dev does not depend on pkm-cell $version: $(field "$dev" Depends)"
contents=$(dpkg-deb -c "$deb") dev_contents=$(dpkg-deb -c "$dev")
for program in pkmctl pkm-plant-server pkm-supervisor pkm-controller pkm-trajectory pkm-logger pkm-process; do
  grep -q " ./usr/bin/$program$" <<<"$contents" || fail "no /usr/bin/$program in pkm-cell"
done
! grep -q "\.a$\|/include/" <<<"$contents" || fail "pkm-cell holds static libraries or headers"
grep -q "/cmake/pkm_cell/pkm_cellConfig.cmake$" <<<"$dev_contents" || fail "no CMake package in -dev"

# 3. lintian: no errors; its warnings printed.
lintian --no-tag-display-limit "$deb" "$dev" > "$work/lintian.log" 2>&1 || true
grep -q "^E: " "$work/lintian.log" && fail "lintian errors: $(grep "^E: " "$work/lintian.log")"
echo "[figure] lintian: 0 errors, $(grep -c "^W: " "$work/lintian.log") warnings ($(sed -n 's/^W: [^:]*: \([a-z-]*\).*/\1/p' "$work/lintian.log" | sort | uniq -c | xargs))"

# 4. Installed into a temporary root by dpkg (its own database; the root has no libc of its own,
# so Depends are not enforced there: this machine's libraries run the programs).
root=$work/root
mkdir -p "$root/var/lib/dpkg/updates" "$root/var/lib/dpkg/info"
touch "$root/var/lib/dpkg/status"
dpkg --root="$root" --force-depends -i "$deb" > "$work/dpkg.log" 2>&1 || fail "dpkg -i: $(cat "$work/dpkg.log")"
for program in pkmctl pkm-plant-server pkm-supervisor pkm-controller pkm-trajectory pkm-logger pkm-process; do
  said=$("$root/usr/bin/$program" --version 2>&1) || fail "$program --version: $said"
  [ "$said" = "$program $version" ] || fail "$program --version said: $said"
done

# 5. The main job from the root's programs alone: the source tree (and the build tree in it)
# hidden under an empty tmpfs in a private mount namespace.
graph=usr/share/pkm_cell/deploy/graphs/exp6_delta_cell.pbtxt
mkdir -p "$work/run_package" "$work/run_tree"
hide=""
if [[ "$work" == "$source"/* ]]; then
  fail "the test's folder $work is inside the source tree it hides: set TMPDIR elsewhere"
elif unshare --mount true 2>/dev/null; then
  hide="unshare --mount"
  hidden="mount -t tmpfs none '$source' && [ -z \"\$(ls '$source')\" ] &&"
else
  echo "note: no private mount namespace here; the source tree stays visible"
  hidden=""
fi
(cd "$work/run_package" &&
  $hide sh -c "$hidden '$root/usr/bin/pkmctl' launch '$root/$graph' --domain $domain --json" \
    > launch.json 2> launch.err) || fail "the package's main job: $(tail -20 "$work/run_package/launch.err")"
(cd "$work/run_tree" &&
  "$pkmctl" launch "$source/deploy/graphs/exp6_delta_cell.pbtxt" --domain "$domain" --json \
    > launch.json 2> launch.err) || fail "the build tree's main job: $(tail -20 "$work/run_tree/launch.err")"
rmse() { python3 -c 'import json,sys; t=open(sys.argv[1]).read(); r=json.loads(t[t.index("{"):]); assert r["ok"], t; print(repr(r["plant"]["rmse_translation_mm"]))' "$1"; }
package_rmse=$(rmse "$work/run_package/launch.json") || fail "package run: $(cat "$work/run_package/launch.json")"
tree_rmse=$(rmse "$work/run_tree/launch.json") || fail "tree run: $(cat "$work/run_tree/launch.json")"
echo "[figure] main job RMSE_T: package $package_rmse mm, build tree $tree_rmse mm${hide:+ (source tree hidden)}"
[ "$package_rmse" = "$tree_rmse" ] || fail "RMSE_T differs: package $package_rmse, build tree $tree_rmse"
grep -q "$source" "$work/run_package/launch.err" "$work/run_package/launch.json" &&
  fail "the package's run names the source tree"

# 6. The three-host bundles of the root's pkmctl: the installed programs, install.sh into the root,
# systemd-analyze verify against it (systemd's own units copied in for the dependencies).
"$root/usr/bin/pkmctl" deploy "$root/usr/share/pkm_cell/deploy/graphs/exp6_delta_three_hosts.pbtxt" \
  --out "$work/bundles" > "$work/deploy.log" 2>&1 || fail "deploy: $(cat "$work/deploy.log")"
grep -q "the units start /usr/bin (Debian package pkm-cell $version)" "$work/deploy.log" ||
  fail "deploy's summary: $(cat "$work/deploy.log")"
units=$(grep -h "^ExecStart=" "$work"/bundles/*/systemd/*.service)
[ "$(grep -c . <<<"$units")" = 5 ] || fail "expected 5 services: $units"
! grep -v "^ExecStart=/usr/bin/pkm-[a-z-]* --graph /opt/pkm-cell/" <<<"$units" ||
  fail "a unit starts something else than an installed program: $units"
DESTDIR=$root sh "$work/bundles/a/install.sh" > "$work/install.log" 2>&1 ||
  fail "install.sh: $(cat "$work/install.log")"
mkdir -p "$root/usr/lib/systemd"
cp -r /usr/lib/systemd/system "$root/usr/lib/systemd/"
(cd "$root/etc/systemd/system" &&
  SYSTEMD_LOG_LEVEL=warning systemd-analyze verify --man=no --root="$root" pkm-exp6_delta_three_hosts-* \
    > "$work/verify.log" 2>&1) || fail "systemd-analyze verify: $(cat "$work/verify.log")"
echo "[figure] host a's units installed by install.sh into the root pass systemd-analyze verify: $(cd "$root/etc/systemd/system" && ls pkm-exp6_delta_three_hosts-* | xargs)"
echo "ok"
