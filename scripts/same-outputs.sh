#!/usr/bin/env bash
# Whether two builds of tisphi give the same outputs, byte for byte, on the check cases of a
# refactor: final.csv, probes.csv, checkpoint.bin and every ParaView frame of short runs of the
# column collapse (leap-frog, symplectic Euler, RK4; and with viscous damping), the Verlet dam
# break, the cylinder drop (a free body, two-way coupled), the plate drag (a prescribed body),
# the 3D hydrostatic box, the wheel with a Coulomb (frictional) rim, and the wheel and the
# cylinder drop with sleeping soil.
#
#   scripts/same-outputs.sh OLD_BINARY NEW_BINARY [WORK_DIR]
#
# Exits 0 when every file of every case is identical, 1 otherwise (naming the files that
# differ). run.json is left out (it holds the wall-clock time).
set -euo pipefail
old=$1
new=$2
work=${3:-$(mktemp -d -t tisphi-same-XXXXXX)}
mkdir -p "$work"
cd "$(dirname "$0")/.."

cases=(
  "column_lf|scenes/column_collapse.toml|simulation.spacing=0.005 simulation.end_time=0.1 output.interval=0.05"
  "column_se|scenes/column_collapse.toml|simulation.spacing=0.005 simulation.end_time=0.1 output.interval=0.05 simulation.integrator=symplectic_euler"
  "column_rk4|scenes/column_collapse.toml|simulation.spacing=0.005 simulation.end_time=0.1 output.interval=0.05 simulation.integrator=rk4"
  "column_damped|scenes/column_collapse.toml|simulation.spacing=0.005 simulation.end_time=0.1 output.interval=0.05 stabilisation.damping.enabled=true"
  "dambreak_verlet|scenes/dambreak.toml|simulation.spacing=0.04 simulation.end_time=0.3 output.interval=0.1"
  "cylinder_drop|scenes/cylinder_drop.toml|simulation.spacing=0.004 simulation.end_time=0.05 output.interval=0.025"
  "plate_drag|scenes/plate_drag.toml|simulation.spacing=0.002 simulation.end_time=0.01 output.interval=0.005"
  "hydrostatic_3d|scenes/hydrostatic_3d.toml|simulation.end_time=0.05 output.interval=0.025"
  "wheel_coulomb|scenes/wheel.toml|simulation.spacing=0.004 simulation.end_time=0.02 output.interval=0.01 bodies.0.friction_angle=20"
  "wheel_sleep|scenes/wheel.toml|simulation.spacing=0.008 simulation.end_time=0.15 output.interval=0.05 sleep.enabled=true sleep.speed=0.003 sleep.body_zone=1"
  "cylinder_sleep|scenes/cylinder_drop.toml|simulation.spacing=0.004 simulation.end_time=0.1 output.interval=0.05 sleep.enabled=true sleep.speed=0.003 sleep.body_zone=1"
)

status=0
for case in "${cases[@]}"; do
  IFS='|' read -r name scene sets <<<"$case"
  args=()
  for s in $sets; do args+=(--set "$s"); done
  for which in old new; do
    bin=$old
    [ "$which" = new ] && bin=$new
    rm -rf "$work/$which/$name"
    "$bin" run "$scene" --quiet --threads 2 --out "$work/$which/$name" "${args[@]}" \
      >"$work/$name.$which.log" 2>&1 || { echo "$name: $which run failed, see $work/$name.$which.log"; status=1; }
  done
  files=$(cd "$work/old/$name" && find . -type f ! -name run.json | sort)
  same=0
  differ=0
  for f in $files; do
    if cmp -s "$work/old/$name/$f" "$work/new/$name/$f"; then
      same=$((same + 1))
    else
      echo "$name: $f differs"
      differ=$((differ + 1))
    fi
  done
  if [ "$(cd "$work/new/$name" && find . -type f ! -name run.json | sort)" != "$files" ]; then
    echo "$name: the two runs wrote different sets of files"
    differ=$((differ + 1))
  fi
  echo "$name: $same files identical, $differ differ"
  [ "$differ" -eq 0 ] || status=1
done
exit $status
