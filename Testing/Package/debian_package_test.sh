#!/usr/bin/env bash
# The Debian package: built by scripts/package.sh (its own build, installed layout), holding
# the CLI, the plugin in ParaView's plugin folder with its autoload list and paraview.conf,
# the presets; depending on ParaView 5.11 and the libraries the binaries link. Then installed
# for real (dpkg -i: root, as on the CI machine; the test runs alone): the CLI runs from PATH
# with the installed presets, ParaView's GUI loads the plugin by itself (no PV_PLUGIN_PATH),
# and dpkg -r leaves nothing behind.
# Usage: debian_package_test.sh PACKAGE_BUILD_DIR DATA_DIR
set -u
root=$(cd "$(dirname "$0")/../.." && pwd)
build=$1 data=$2
failures=0 checks=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); checks=$((checks + 1)); }
pass() { echo "ok:   $*"; checks=$((checks + 1)); }
if dpkg -s neuroglow >/dev/null 2>&1; then
  echo "FAIL: a neuroglow package is installed already; remove it (dpkg -r neuroglow) to run this test"; exit 1
fi
deb=$(bash "$root/scripts/package.sh" "$build" | tail -n 1)
if [ ! -s "$deb" ]; then echo "FAIL: no package built"; exit 1; fi
pass "built $(basename "$deb") ($(du -k "$deb" | cut -f1) kB)"
libdir=usr/lib/$(dpkg-architecture -qDEB_HOST_MULTIARCH 2>/dev/null || gcc -print-multiarch)
contents=$(dpkg-deb -c "$deb")
missing=""
for f in usr/bin/neuroglow usr/bin/neuroglow-report-pdf usr/bin/paraview.conf "$libdir/paraview-5.11/plugins/NeuroGlow/NeuroGlow.so" \
  "$libdir/paraview-5.11/plugins/neuroglow.plugins.xml" usr/share/neuroglow/Presets/T1Brain.json \
  usr/share/neuroglow/Presets/EmissionRamp.json; do
  grep -q " \./$f\$" <<< "$contents" || missing="$missing $f"
done
[ -z "$missing" ] && pass "holds the CLI, the plugin, its autoload list, paraview.conf and the presets" || fail "missing:$missing"
depends=$(dpkg-deb -f "$deb" Depends)
lacking=""
for p in "paraview (>= 5.11)" "paraview (<< 5.12)" libgdcm libssl libqt5widgets libinsighttoolkit; do
  grep -q "$p" <<< "$depends" || lacking="$lacking '$p'"
done
[ -z "$lacking" ] && pass "depends on ParaView 5.11 and the linked libraries' packages" || fail "Depends lacks$lacking: $depends"

trap 'dpkg -r neuroglow >/dev/null 2>&1' EXIT
if ! dpkg -i "$deb" > "$build/dpkg-install.log" 2>&1; then
  fail "dpkg -i: $(tail -3 "$build/dpkg-install.log")"
else
  pass "installs with dpkg -i"
  tf=$(neuroglow lao --help | grep -o "/[^ ]*T1Brain.json" | head -1)
  if [ "$(command -v neuroglow)" = /usr/bin/neuroglow ] && [ "$tf" = /usr/share/neuroglow/Presets/T1Brain.json ] && [ -s "$tf" ] &&
     neuroglow info "$data/ch2bet.nii.gz" > /dev/null; then
    pass "the CLI runs from PATH and defaults to the installed presets ($tf)"
  else
    fail "CLI: $(command -v neuroglow), default preset '$tf'"
  fi
  log=$(env -u PV_PLUGIN_PATH PARAVIEW_LOG_PLUGIN_VERBOSITY=0 "$root/Testing/Scripts/with-xvfb.sh" \
    timeout 120 paraview --dr --exit 2>&1)
  if grep -q "Importing plugin: \*\*NeuroGlow\*\*" <<< "$log" && grep -q "filename: /$libdir/paraview-5.11/plugins/NeuroGlow/NeuroGlow.so" <<< "$log"; then
    pass "ParaView's GUI loads the installed plugin at start by itself"
  else
    fail "ParaView did not load the installed plugin: $(grep -i "neuroglow\|plugin conf" <<< "$log" | head -5)"
  fi
  dpkg -r neuroglow > /dev/null 2>&1
  if [ ! -e /usr/bin/neuroglow ] && [ ! -e /usr/bin/paraview.conf ] && [ ! -e "/$libdir/paraview-5.11/plugins/NeuroGlow" ]; then
    pass "dpkg -r removes it all"
  else
    fail "left behind after dpkg -r: $(ls -d /usr/bin/neuroglow /usr/bin/paraview.conf "/$libdir/paraview-5.11/plugins/NeuroGlow" 2>/dev/null)"
  fi
fi
echo "$((checks - failures)) passed, $failures failed"
[ $failures -eq 0 ]
