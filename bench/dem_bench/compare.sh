#!/usr/bin/env bash
# Runs the DEM benchmark case in calbench and in LIGGGHTS 3.8 (`apt-get install liggghts`) and
# prints particle-steps per second of both, side by side, from the same runs.
#   bench/dem_bench/compare.sh CALBENCH_EXE [STEPS] [N...]      e.g. compare.sh build/release/bench/calbench 2000 5000 50000
# Each row: calbench first (it decides when the bed is at rest), then LIGGGHTS with the same
# time step, insertion height and number of settling steps. Threads: 1 and 2 (LIGGGHTS: mpirun -np 2).
# SETTLE_TIME (seconds of simulated time, default 0 = until at rest) fixes the untimed settling
# between the phases, which keeps the N = 50,000 rows affordable; THREADS (default "1 2") picks the rows; REPEAT (default 2) runs of each code alternate and the best of each is kept: on a shared
# machine the slowest runs measure the neighbours, not the code.
# BED_STATES=DIR settles each N once per code and times the bed on that state in every repeat
# (calbench --checkpoint DIR/calbench_N.state, LIGGGHTS write_restart + in.replay): the bed is
# then truly at rest (SETTLE_TIME=0: calbench's rest criterion, mean speed < 1 mm/s; LIGGGHTS
# settles the same number of steps) and a repeat costs only the timed steps. The settle phase
# is timed in separate short runs. The states are kept in DIR for the next call.
#
# Profiling one bed (the same state for both codes' replays; the counts are deterministic, unlike
# times on a shared machine):
#   calbench dem bench --n 50000 --steps 2000 --settle-time 0.15 --checkpoint bed.state     # once
#   valgrind --tool=callgrind --toggle-collect='*Simulation::advance*' \
#       calbench dem bench --n 50000 --threads 1 --steps 300 --checkpoint bed.state --json   # bed only
#   liggghts -in liggghts/in.bench -var SAVE 1 -var RESTART bed.restart ... (as below)      # once
#   valgrind --tool=callgrind --toggle-collect='*Verlet::run*' liggghts -in liggghts/in.replay \
#       -var RESTART bed.restart -var DT <time_step> -var STEPS 300 -var PX 1 -log none
# state_fnv1a in the JSON is a hash of the final state: equal hashes, same numbers to the byte.
set -euo pipefail
# On a machine shared with other jobs, spinning OpenMP threads wait for descheduled partners at
# every barrier; sleeping waiters measured 5-9x faster with 2 threads here.
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-passive}
exe=${1:?path of the calbench program}
steps=${2:-2000}
shift 2 || true
sizes=("${@:-5000}")
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

loop_time() {  # the n-th "Loop time of T on P procs for S steps" after a CALBENCH marker
  awk -v marker="$2" '$0 ~ marker {found=1; next} found && /^Loop time of/ {print $4; exit}' "$1"
}

printf '%-7s %-3s | %-10s %-10s | %-10s %-10s | %-6s %-6s | %s\n' N thr "calbench" "LIGGGHTS" "calbench" "LIGGGHTS" ratio ratio "calbench peak RSS beyond the program"
printf '%-7s %-3s | %-21s | %-21s | %-13s |\n' "" "" "settle [M p-steps/s]" "bed [M p-steps/s]" "settle  bed"
states=${BED_STATES:-}
[ -n "$states" ] && mkdir -p "$states"
max() { python3 -c "print(max($1, $2))"; }
for n in "${sizes[@]}"; do
  zins=$(python3 -c "import math; n=$n; r=2.5e-3; print(n*4/3*math.pi*r**3/0.25/(math.pi*(0.05-r)**2)+2*r)")
  if [ -n "$states" ]; then
    ours_state="$states/calbench_$n.state"; lig_state="$states/liggghts_$n.restart"; meta="$states/calbench_$n.json"
    if [ ! -f "$ours_state" ] || [ ! -f "$meta" ]; then
      echo "settling N = $n once per code into $states (untimed) ..." >&2
      "$exe" dem bench --n "$n" --threads 2 --steps "$steps" --settle-time "${SETTLE_TIME:-0}" --checkpoint "$ours_state" --json > "$meta.part"
      mv "$meta.part" "$meta"
      rm -f "$lig_state"
    fi
    read -r dt settled_at < <(python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); print(d["time_step"], d["settled_at"])' "$meta")
    if [ ! -f "$lig_state" ]; then
      settle=$(python3 -c "print(max(1, round($settled_at/$dt) - $steps - 1))")
      (cd "$work" && OMP_NUM_THREADS=1 mpirun --allow-run-as-root --oversubscribe -np 2 liggghts -in "$here/liggghts/in.bench" \
          -var N "$n" -var DT "$dt" -var ZINS "$zins" -var STEPS "$steps" -var SETTLE "$settle" -var PX 2 \
          -var SAVE 1 -var RESTART "$lig_state.part" -log none > "$work/save_$n.txt" 2>&1) || { cat "$work/save_$n.txt" >&2; exit 1; }
      mv "$lig_state.part" "$lig_state"
    fi
  fi
  for threads in ${THREADS:-1 2}; do
    s_ours=0; b_ours=0; s_lig=0; b_lig=0
    runner=(liggghts)
    px=1
    if [ "$threads" = 2 ]; then runner=(mpirun --allow-run-as-root --oversubscribe -np 2 liggghts); px=2; fi
    for repeat in $(seq "${REPEAT:-2}"); do
      if [ -n "$states" ]; then
        # Settle phase: a short run whose bed phase starts at once (not at rest; its figure is unused).
        json=$("$exe" dem bench --n "$n" --threads "$threads" --steps "$steps" --settle-time 1e-9 --json)
        s=$(python3 -c 'import json,sys; print(json.loads(sys.stdin.read())["settle"]["particle_steps_per_s"])' <<<"$json")
        json=$("$exe" dem bench --n "$n" --threads "$threads" --steps "$steps" --checkpoint "$ours_state" --json)
        read -r rss b < <(python3 -c 'import json,sys; d=json.loads(sys.stdin.read()); print(d["peak_rss_bytes_per_particle"], d["bed"]["particle_steps_per_s"])' <<<"$json")
        out="$work/out_${n}_${threads}.txt"
        (cd "$work" && OMP_NUM_THREADS=1 "${runner[@]}" -in "$here/liggghts/in.bench" -var N "$n" -var DT "$dt" \
            -var ZINS "$zins" -var STEPS "$steps" -var SETTLE 1 -var PX "$px" -log none > "$out" 2>&1)
        s_lig=$(max "$s_lig" "$n*$steps/$(loop_time "$out" "CALBENCH settle phase")")
        (cd "$work" && OMP_NUM_THREADS=1 "${runner[@]}" -in "$here/liggghts/in.replay" -var RESTART "$lig_state" -var DT "$dt" \
            -var STEPS "$steps" -var PX "$px" -log none > "$out" 2>&1)
        b_lig=$(max "$b_lig" "$n*$steps/$(loop_time "$out" "CALBENCH bed phase")")
      else
        json=$("$exe" dem bench --n "$n" --threads "$threads" --steps "$steps" --settle-time "${SETTLE_TIME:-0}" --json)
        read -r dt settled_at rss s b < <(python3 -c '
import json,sys; d=json.loads(sys.stdin.read())
print(d["time_step"], d["settled_at"], d["peak_rss_bytes_per_particle"], d["settle"]["particle_steps_per_s"], d["bed"]["particle_steps_per_s"])' <<<"$json")
        settle=$(python3 -c "print(max(1, round($settled_at/$dt) - $steps - 1))")
        out="$work/out_${n}_${threads}.txt"
        (cd "$work" && OMP_NUM_THREADS=1 "${runner[@]}" -in "$here/liggghts/in.bench" -var N "$n" -var DT "$dt" \
            -var ZINS "$zins" -var STEPS "$steps" -var SETTLE "$settle" -var PX "$px" -log none > "$out" 2>&1)
        s_lig=$(max "$s_lig" "$n*$steps/$(loop_time "$out" "CALBENCH settle phase")")
        b_lig=$(max "$b_lig" "$n*$steps/$(loop_time "$out" "CALBENCH bed phase")")
      fi
      s_ours=$(max "$s_ours" "$s"); b_ours=$(max "$b_ours" "$b")
    done
    python3 -c "
n,t,so,sl,bo,bl,rss=$n,$threads,$s_ours,$s_lig,$b_ours,$b_lig,$rss
print(f'{n:<7} {t:<3} | {so/1e6:<10.2f} {sl/1e6:<10.2f} | {bo/1e6:<10.2f} {bl/1e6:<10.2f} | {so/sl:<6.2f} {bo/bl:<6.2f} | {rss:.0f} B/particle')"
  done
  if [ -n "$states" ]; then
    python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); print("  N = %s: bed from rest at t = %.3f s, coordination %.2f" % (sys.argv[2], d["settled_at"], d["bed"]["coordination_number"]))' "$meta" "$n"
  fi
done
echo "best of ${REPEAT:-2} alternating runs per code"
echo "machine load while running (others share the cores): $(cut -d' ' -f1-3 /proc/loadavg)"
