#!/usr/bin/env bash
# The GPU check: the device-parity tests and the benchmark of the wgpu backend on a real GPU,
# written to one table. Two halves:
#
#   scripts/gpu-check.sh prepare   # here (with Rust): build, put the binaries in dist/gpu/ and
#                                  # the Vulkan loader's .deb files in .gl/ (both git-ignored)
#   scripts/gpu-check.sh run OUT   # there (no Rust needed): unpack the loader, run the parity
#                                  # tests and the benchmarks, write OUT/gpu-check.md
#
# With the `device` tool: run "scripts/gpu-check.sh run $OUT" with carry [".gl", "dist/gpu"].
# Budget: under 8 minutes on one H100 (parity about 1 minute, benchmarks about 4, the 400k plate
# drag to 0.1 s at most 3).
set -euo pipefail
cd "$(dirname "$0")/.."
case "${1:-}" in
prepare)
  cargo build --release
  cargo test --release --test gpu_parity --no-run
  mkdir -p dist/gpu .gl
  cp target/release/tisphi dist/gpu/
  cp "$(ls -t target/release/deps/gpu_parity-* | grep -v '\.d$' | head -1)" dist/gpu/gpu_parity
  strip dist/gpu/tisphi dist/gpu/gpu_parity
  grep -qx '/.gl/' .git/info/exclude || echo /.gl/ >> .git/info/exclude
  grep -qx '/dist/' .git/info/exclude || echo /dist/ >> .git/info/exclude
  o='-oAPT::Architecture=amd64 -oAPT::Architectures=amd64 -oDir::State::Lists=/tmp/amd64'
  mkdir -p /tmp/amd64/partial
  apt-get $o update -q
  (cd .gl && apt-get $o download libvulkan1)
  du -sh dist/gpu .gl
  ;;
run)
  out="${2:?usage: scripts/gpu-check.sh run OUT}"
  mkdir -p "$out"
  if ! ldconfig -p | grep -q libvulkan; then
    for f in .gl/*.deb; do dpkg -x "$f" /; done
    ldconfig
  fi
  nvidia_icd=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
  [ -e "$nvidia_icd" ] && export VK_DRIVER_FILES="$nvidia_icd"
  export WGPU_BACKEND=vulkan TISPHI_REQUIRE_GPU=1
  report="$out/gpu-check.md"
  {
    echo "# GPU check, $(date -u +%Y-%m-%d)"
    echo
    echo '```'
    nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv 2>&1 || true
    dist/gpu/tisphi devices 2>&1 | grep -v XDG_RUNTIME_DIR
    echo '```'
    echo
    echo "## Parity with the CPU"
    echo '```'
    timeout 120 dist/gpu/gpu_parity --nocapture --test-threads 1 2>&1 | grep -v XDG_RUNTIME_DIR | grep -E "identical|largest|within|yielding|whole steps|test result|FAILED|panicked" || true
    echo '```'
    echo
    echo "## Benchmarks (ms per step; bytes per particle of device memory)"
    echo '```'
    for p in f32 f64; do
      timeout 100 dist/gpu/tisphi bench --backend gpu --precision $p --filter "column 2D" --large --steps 200 --warm-up 20 2>&1 | grep -v XDG_RUNTIME_DIR || true
      timeout 60 dist/gpu/tisphi bench --backend gpu --precision $p --filter "column 3D" --large --steps 100 --warm-up 10 2>&1 | grep -v XDG_RUNTIME_DIR || true
      timeout 40 dist/gpu/tisphi bench --backend gpu --precision $p --filter "plate drag" --steps 200 --warm-up 20 2>&1 | grep -v XDG_RUNTIME_DIR || true
      timeout 30 dist/gpu/tisphi bench --backend gpu --precision $p --filter "dambreak" --steps 200 --warm-up 20 2>&1 | grep -v XDG_RUNTIME_DIR || true
    done
    echo '```'
    echo
    echo "## The 400k-particle plate drag to 0.1 s (paper: 3.6 h on a laptop GPU)"
    echo '```'
    timeout 180 dist/gpu/tisphi run scenes/plate_drag.toml --backend gpu \
      --set simulation.spacing=0.00022 --set simulation.precision=f32 --quiet \
      --out "$out/plate_drag_400k" 2>&1 | grep -v XDG_RUNTIME_DIR || true
    echo '```'
  } 2>&1 | tee "$report"
  ;;
*)
  echo "usage: scripts/gpu-check.sh prepare | run OUT" >&2
  exit 2
  ;;
esac
