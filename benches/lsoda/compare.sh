#!/usr/bin/env bash
# Study throughput per core, side by side: `gearsim study run --threads 1` on a Monte Carlo
# of the shipped vertical drop (vertical_mc.toml, 2000 cases, the whole command timed),
# against the same equations in scipy's LSODA at the same tolerances (drop_vertical.py,
# 200 cases), each the best of ROUNDS runs (default 3). Needs python3 with numpy and scipy.
# Prints cases per second and the ratio.
set -euo pipefail
cd "$(dirname "$0")"
bin="${GEARSIM:-}"
if [ -z "$bin" ]; then
  cargo build --release --quiet --bin gearsim
  bin="$(cargo metadata --format-version 1 --no-deps | python3 -c 'import json,sys; print(json.load(sys.stdin)["target_directory"])')/release/gearsim"
fi
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
# Each side runs ROUNDS times, alternating, and keeps its best rate: on a shared machine
# other work only ever adds time, so the best of a few runs is the least disturbed one.
# Both run on the same core (the machine's cores are not equally disturbed: with only the
# Python side pinned, the ratio moved between 33 and 51 from one run of this script to the
# next on 2026-12-24).
rounds="${ROUNDS:-3}"
g=0
p=0
for _ in $(seq "$rounds"); do
  rm -rf "$out/mc"
  start=$(date +%s.%N)
  taskset -c 0 "$bin" study run vertical_mc.toml --threads 1 --out "$out/mc" --quiet
  end=$(date +%s.%N)
  g=$(python3 -c "print(max($g, 2000 / ($end - $start)))")
  r=$(taskset -c 0 python3 drop_vertical.py 200 | tail -1 | awk '{print $(NF-3)}')
  p=$(python3 -c "print(max($p, $r))")
done
python3 -c "g, p = $g, $p; print(f'gearsim study run, 1 thread: {g:.0f} cases/s; scipy LSODA: {p:.1f} cases/s; ratio {g / p:.1f}x (best of $rounds runs each)')"
