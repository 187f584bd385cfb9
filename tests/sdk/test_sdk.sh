#!/usr/bin/env bash
# The plugin SDK as someone outside this repository uses it: install seisph, build
# share/examples/plugin against the installed package for 2D and 3D, load it with --plugin-path,
# run a case in each dimension: the constitutive plugin `tresca` (2D and 3D) and the boundary
# plugin `gate` (a lifting retaining plate, 2D).
set -euo pipefail
build="$1"; source="$2"
work="$build/sdk-test"
rm -rf "$work"
cmake --install "$build" --prefix "$work/prefix" > "$work.install.log" 2>&1 || { cat "$work.install.log"; exit 1; }
# the SDK headers must compile cleanly in a user's warning-enabled build too
cmake -S "$source/share/examples/plugin" -B "$work/plugin" -DCMAKE_PREFIX_PATH="$work/prefix" \
  -DCMAKE_CXX_FLAGS="-Wall -Wextra" > "$work.configure.log" 2>&1 || { cat "$work.configure.log"; exit 1; }
cmake --build "$work/plugin" -j1 > "$work.build.log" 2>&1 || { cat "$work.build.log"; exit 1; }
if grep -q "warning:" "$work.build.log"; then cat "$work.build.log"; exit 1; fi
# seisph_add_plugin builds each plugin for both dimensions: seisph_<name>.so and .3d.so (an SDK
# built with -DSEISPH_BUILD_3D=OFF has no 3D core: then the 2D ones only)
if [ -e "$work/prefix/lib/libseisph-core-3d.so" ]; then has3d=1; dims="(2D, 3D)"; else has3d=0; dims="(2D)"; fi
files="seisph_tresca.so seisph_gate.so"
[ "$has3d" = 1 ] && files="$files seisph_tresca.3d.so seisph_gate.3d.so"
for f in $files; do
  test -f "$work/plugin/$f" || { echo "seisph_add_plugin did not build $f"; ls "$work/plugin"; exit 1; }
done
seisph="$work/prefix/bin/seisph"
# the installed executable finds its own plugins and the new one through --plugin-path, and
# says which dimensions each is built for
"$seisph" plugins --plugin-path "$work/plugin" | tee "$work.plugins.txt"
grep -qF "tresca  [constitutive]  $dims " "$work.plugins.txt"
grep -qF "linear_elastic  [constitutive]  $dims " "$work.plugins.txt"
grep -qF "gate  [boundary]  $dims " "$work.plugins.txt"
OMP_NUM_THREADS=1 "$seisph" run "$source/share/examples/plugin/case.toml" --plugin-path "$work/plugin" --out "$work/run" --quiet
grep -q '"status": "ok"' "$work/run/summary.json"
grep -q '"tresca"' "$work/run/summary.json"
if [ "$has3d" = 0 ]; then
  # no 3D: a 3D case is refused (exit 2), saying so
  set +e
  out=$("$seisph" run "$source/share/examples/plugin/case_3d.toml" --plugin-path "$work/plugin" --out "$work/run3d" --quiet 2>&1); code=$?
  set -e
  echo "$out"
  test "$code" -eq 2
  echo "$out" | grep -q "this seisph was built without 3D"
else
# the same executable runs the 3D case ([case] dimension = 3) with the plugin's 3D build
OMP_NUM_THREADS=1 "$seisph" run "$source/share/examples/plugin/case_3d.toml" --plugin-path "$work/plugin" --out "$work/run3d" --quiet
grep -q '"status": "ok"' "$work/run3d/summary.json"
grep -q '"tresca"' "$work/run3d/summary.json"
head -1 "$work/run3d/particles/final.csv" | grep -q "^id,kind,material,x,y,z," \
  || { echo "the 3D run did not write 3D particles"; exit 1; }
# a plugin built for 2D only: a 3D case asking for it is refused (exit 2), saying so
mkdir -p "$work/only2d"
cp "$work/plugin/seisph_tresca.so" "$work/only2d/"
set +e
out=$("$seisph" run "$source/share/examples/plugin/case_3d.toml" --plugin-path "$work/only2d" --out "$work/run3d-2" --quiet 2>&1); code=$?
set -e
echo "$out"
test "$code" -eq 2
echo "$out" | grep -q "plugin 'tresca' offers only 2D"
# DIMENSIONS 2: the SDK builds the 2D library only
cat > "$work/only2d.cmake" <<EOF2
cmake_minimum_required(VERSION 3.20)
project(only2d LANGUAGES CXX)
find_package(seisph REQUIRED)
seisph_add_plugin(tresca SOURCES $source/share/examples/plugin/tresca.cpp DIMENSIONS 2)
EOF2
mkdir -p "$work/only2d-src" && cp "$work/only2d.cmake" "$work/only2d-src/CMakeLists.txt"
cmake -S "$work/only2d-src" -B "$work/only2d-build" -DCMAKE_PREFIX_PATH="$work/prefix" > "$work.only2d.log" 2>&1 \
  && cmake --build "$work/only2d-build" -j1 >> "$work.only2d.log" 2>&1 || { cat "$work.only2d.log"; exit 1; }
test -f "$work/only2d-build/seisph_tresca.so"
test ! -e "$work/only2d-build/seisph_tresca.3d.so"
fi
# without the path the plugin is not found, and the error names the valid ones
set +e
out=$("$seisph" run "$source/share/examples/plugin/case.toml" --out "$work/run2" --quiet 2>&1); code=$?
set -e
test "$code" -eq 2
echo "$out" | grep -q "unknown plugin 'tresca'"

# ---- the boundary plugin: its parameters are described, and the gate holds, then lets go
"$seisph" plugins --plugin-path "$work/plugin" --describe gate | tee "$work.gate.txt"
grep -qF "gate  [boundary]  $dims " "$work.gate.txt"
for p in x y_min y_max side lift_speed lift_start layers slip; do
  grep -q "^  $p (" "$work.gate.txt" || { echo "gate: parameter '$p' not described"; exit 1; }
done
gate_case="$source/share/examples/plugin/gate_case.toml"
face=0.1 dx=0.005  # the gate's face and the spacing in gate_case.toml
# largest x of a soil particle in a run's final state
soil_max_x() { awk -F, 'NR > 1 && $2 == "soil" && (m == "" || $4 > m) { m = $4 } END { print m }' "$1/particles/final.csv"; }
OMP_NUM_THREADS=1 "$seisph" run "$gate_case" --plugin-path "$work/plugin" --out "$work/gate" --quiet
grep -q '"status": "ok"' "$work/gate/summary.json"
# lifted at t = 0.05 s, the column slumps out under the plate: soil well past its face
lifted=$(soil_max_x "$work/gate")
echo "gate lifted: soil reaches x = $lifted m (face $face m)"
awk -v m="$lifted" -v f="$face" -v d="$dx" 'BEGIN { exit !(m > f + 2 * d) }' \
  || { echo "gate: the soil did not flow past the lifted gate"; exit 1; }
# and the plate itself went up by lift_speed (t_end - lift_start) = 0.35 m: its lowest particle
# centre, dx/2 above the tank floor at the start, is at 0.3525 m
gate_low=$(awk -F, 'NR > 1 && $3 == "gate" && (m == "" || $5 < m) { m = $5 } END { print m }' "$work/gate/particles/final.csv")
awk -v y="$gate_low" 'BEGIN { exit !(y > 0.3525 - 1e-6 && y < 0.3525 + 1e-6) }' \
  || { echo "gate: lowest plate particle at y = $gate_low m, expected 0.3525 m"; exit 1; }
# never lifted, the plate retains the column for the whole run: nothing beyond its face
OMP_NUM_THREADS=1 "$seisph" run "$gate_case" --plugin-path "$work/plugin" --out "$work/gate-held" \
  --set boundaries.gate.lift_speed=0 --quiet
grep -q '"status": "ok"' "$work/gate-held/summary.json"
held=$(soil_max_x "$work/gate-held")
echo "gate held: soil reaches x = $held m"
awk -v m="$held" -v f="$face" -v d="$dx" 'BEGIN { exit !(m <= f + d) }' \
  || { echo "gate: soil leaked through the fixed gate"; exit 1; }
echo "SDK test passed"
