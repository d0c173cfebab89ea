#!/usr/bin/env bash
# Campaign throughput of `calbench calibrate`: runs per hour of one small campaign run
#   serial   one process, one run at a time (`calibrate --jobs 1`)
#   mpi 1w   `mpirun -np 2`: rank 0 and one worker rank (the MPI layer's own cost against serial)
#   mpi 2w   `mpirun -np 3`: rank 0 and two worker ranks
# and the parallel efficiency of two workers, E = R(2 workers) / (2 R(serial)). Throughput counts
# the design runs over the design phase's wall time (the JSON's design.wall_seconds). The load
# average is printed with every line: on a shared machine other jobs take cores from the workers.
#
#   bash bench/campaign/mpi/benchmark.sh [CALBENCH] [LEVELS]
#
# CALBENCH: the program (default build/release/bench/calbench); LEVELS: levels of the 2-factor
# full factorial (default 3: 9 runs of the quick immersion density test, a few seconds each).
set -euo pipefail
calbench=$(realpath "${1:-build/release/bench/calbench}")
levels=${2:-3}
command -v mpirun >/dev/null || { echo "benchmark: mpirun is not on PATH" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

cat > "$work/bench.toml" <<TOML
[campaign]
name = "mpi_benchmark"
test = "density"
response = "difference"
quick = true
threads = 1
sets = ["bulk.enabled=false", "particle.level=coarse", "samples=2", "immersion.cells_per_diameter=20"]
[design]
kind = "factorial"
levels = $levels
center_points = 0
[[factor]]
symbol = "A"
key = "material.particle_density"
low = 300
high = 350
[[factor]]
symbol = "B"
key = "material.plate_density"
low = 7000
high = 8000
[analysis]
model = "linear"
TOML

mpirun=(mpirun --allow-run-as-root --oversubscribe --bind-to none)
measure() {  # name, extra calibrate options ("" for none), launcher and program...
  local name=$1 extra=$2; shift 2
  local load_before load_after
  load_before=$(cut -d' ' -f1 /proc/loadavg)
  local t0 t1
  t0=$(date +%s.%N)
  # shellcheck disable=SC2086
  "$@" calibrate "$work/bench.toml" --out "$work/$name" --json --no-progress $extra > "$work/$name.json" 2> "$work/$name.err" ||
    { echo "benchmark: $name failed:" >&2; cat "$work/$name.err" >&2; exit 1; }
  t1=$(date +%s.%N)
  load_after=$(cut -d' ' -f1 /proc/loadavg)
  python3 - "$name" "$work/$name.json" "$t0" "$t1" "$load_before" "$load_after" <<'PY'
import json, sys
name, file, t0, t1, lb, la = sys.argv[1:]
j = json.load(open(file))
d = j["design"]
print(json.dumps({"name": name, "workers": j["workers"], "runs": d["done"], "failed": d["failed"],
                  "design_wall_seconds": d["wall_seconds"], "command_wall_seconds": float(t1) - float(t0),
                  "runs_per_hour": 3600.0 * d["done"] / d["wall_seconds"], "load_before": float(lb), "load_after": float(la)}))
PY
}

{
  measure serial "--jobs 1" "$calbench"
  measure mpi_1w "" "${mpirun[@]}" -np 2 "$calbench"
  measure mpi_2w "" "${mpirun[@]}" -np 3 "$calbench"
} > "$work/results.jsonl"

python3 - "$work/results.jsonl" "$(nproc)" <<'PY'
import json, sys
rows = {r["name"]: r for r in map(json.loads, open(sys.argv[1]))}
print(f"calbench calibrate throughput on {sys.argv[2]} cores ({rows['serial']['runs']} runs of the quick immersion density test)")
print(f"{'setup':8} {'workers':>7} {'design s':>9} {'command s':>9} {'runs/h':>8} {'load before/after':>18}")
for r in rows.values():
    print(f"{r['name']:8} {r['workers']:7d} {r['design_wall_seconds']:9.1f} {r['command_wall_seconds']:9.1f} "
          f"{r['runs_per_hour']:8.0f} {r['load_before']:8.2f} / {r['load_after']:<6.2f}")
s, one, two = rows["serial"]["runs_per_hour"], rows["mpi_1w"]["runs_per_hour"], rows["mpi_2w"]["runs_per_hour"]
print(f"speed-up of 2 workers over serial: {two / s:.2f}; parallel efficiency E = R2 / (2 R1) = {two / (2 * s):.2f}")
print(f"MPI with 1 worker against serial: {one / s:.2f} of its throughput; 2 workers against 1 worker: "
      f"{two / one:.2f}, E = {two / (2 * one):.2f}")
print(json.dumps({"rows": list(rows.values()), "speedup": two / s, "efficiency": two / (2 * s),
                  "efficiency_vs_one_worker": two / (2 * one)}))
PY
