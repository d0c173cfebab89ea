#!/usr/bin/env bash
# The repose test's fidelity sweep: how far the angle of repose moves with the stalk's resolution
# level, the reduced Young's modulus and a few apparatus choices, at the paper's optimum (Liu et al.,
# cotton stalk DEM calibration, open access, section 3.2: X1 0.45, X2 0.47, X3 0.16; physical
# 26.45 +- 0.57 deg, EDEM 26.36 deg). Each point is `calbench run repose` with some --set overrides,
# run once per seed (one pile: `repeats=1`, which a point may override), one thread per run and at most
# JOBS runs at once.
#
#   bench/lab/repose_sweep.sh [-x CALBENCH] [-o OUT] [-j JOBS] [-s "1 2 3"] [-p POINTS] [-n] [LABEL...]
#
# POINTS: a file of lines `label  --set key=value ...` (# comments; words split at blanks, a bare
# word is a TOML string: --set apparatus.chassis=none); without it the points below.
# LABELs pick some of the points. OUT gets one folder per run (result.json, artefacts, stderr,
# time.txt) and two CSV files: runs.csv (one line per run) and summary.csv (mean and sd per point).
# A run that is already done in OUT (its result.json exists) is not run again; -n runs nothing and
# only collects the runs found in OUT (e.g. after sweeps of several seed lists into one OUT).
# paired.csv: each point's per-seed difference from the first point (mean, sd, standard error).
set -euo pipefail

calbench=${CALBENCH:-calbench}
out=repose_sweep
jobs=2
seeds="1 2"
points_file=""
collect_only=false
while getopts "x:o:j:s:p:nh" option; do
  case $option in
    x) calbench=$OPTARG ;;
    o) out=$OPTARG ;;
    j) jobs=$OPTARG ;;
    s) seeds=$OPTARG ;;
    p) points_file=$OPTARG ;;
    n) collect_only=true ;;
    *) sed -n '2,17p' "$0"; exit 2 ;;
  esac
done
shift $((OPTIND - 1))

# The default points: the default config (coarse, E = 1e7 Pa, 700 stalks, two-sided lifted
# cylinder, paved chassis) and one change from it each.
default_points=$(cat <<'EOF'
default
modulus_2e6        --set particles.youngs_modulus=2e6
mesh_cylinder      --set apparatus.lifted_cylinder=mesh
chassis_none       --set apparatus.chassis=none
count_1000         --set particles.count=1000
quick              --quick
quick_modulus_1e7  --quick --set particles.youngs_modulus=1e7
quick_modulus_5e7  --quick --set particles.youngs_modulus=5e7
EOF
)
# Not in the default list because of their cost (a pile each, 1 thread): the medium level (49 spheres
# of 2.4 mm against 4 of 5.2 mm: ~12x spheres, ~2x smaller step) measured 13x a coarse pile, 18-21 min
# CPU at 700 stalks; the paper level ~800x (estimated). Add them as points (a file for -p):
#   medium        --set particles.level=medium
#   lift_25mm_s   --set apparatus.lift_speed=0.025
if [[ -n $points_file ]]; then points=$(grep -v '^\s*#' "$points_file" | grep -v '^\s*$'); else points=$default_points; fi
if [[ $# -gt 0 ]]; then
  wanted=" $* "
  points=$(while read -r label rest; do if [[ $wanted == *" $label "* ]]; then echo "$label $rest"; fi; done <<<"$points")
fi
[[ -n $points ]] || { echo "repose_sweep: no point selected" >&2; exit 2; }
$collect_only || command -v "$calbench" >/dev/null || { echo "repose_sweep: no calbench at '$calbench' (-x)" >&2; exit 2; }
command -v jq >/dev/null || { echo "repose_sweep: needs jq" >&2; exit 2; }
mkdir -p "$out"

run_one() {  # label seed overrides...
  local label=$1 seed=$2
  shift 2
  local dir="$out/$label/seed$seed"
  [[ -f $dir/result.json ]] && return 0
  mkdir -p "$dir"
  local started=$SECONDS
  if { TIMEFORMAT='%U %S %R'; time "$calbench" run repose --json --threads 1 --seed "$seed" --out "$dir" --set repeats=1 "$@" \
         >"$dir/stdout.json" 2>"$dir/stderr.txt"; } 2>"$dir/time.txt"; then
    echo "repose_sweep: $label seed $seed done in $((SECONDS - started)) s" >&2
  else
    echo "repose_sweep: $label seed $seed FAILED (see $dir/stderr.txt)" >&2
  fi
}

# A pool of at most `jobs` runs; a line's overrides are split at blanks on purpose.
$collect_only || while read -r label rest; do
  for seed in $seeds; do
    while (($(jobs -rp | wc -l) >= jobs)); do wait -n || true; done
    # shellcheck disable=SC2086
    run_one "$label" "$seed" $rest &
  done
done <<<"$points"
wait

# One line per run: the image angle (mean of the +X and +Y views), each view, the angle from
# particle positions, and the cost.
runs="$out/runs.csv"
echo "label,seed,angle_deg,view_x_deg,view_y_deg,geometric_deg,stalks_in_pile,pile_height_px,at_rest,end_s,steps,time_step_s,cpu_s,wall_s" >"$runs"
while read -r label rest; do
  for seed in $seeds; do
    dir="$out/$label/seed$seed"
    [[ -f $dir/result.json ]] || continue
    read -r user sys real <"$dir/time.txt" || true
    jq -r --arg point "$label" --arg cpu "$(awk -v u="${user:-0}" -v s="${sys:-0}" 'BEGIN{print u+s}')" --arg wall "${real:-}" '
      .details.repeats[0] as $r |
      [$point, .seed, .mean, $r.views[0].angle_deg, $r.views[1].angle_deg, $r.geometric.angle_deg,
       $r.stalks_in_pile, $r.views[0].pile_height_px, $r.at_rest, $r.end_s, $r.steps, $r.time_step_s, ($cpu | tonumber), ($wall | tonumber)]
      | @csv' "$dir/result.json" >>"$runs"
  done
done <<<"$points"

# Mean and sample sd per point (n - 1), of the image angle and of the geometric angle.
awk -F, 'NR == 1 { next }
  { gsub(/"/, "", $1); k = $1; if (!(k in n)) order[++m] = k
    n[k]++; a[k] += $3; aa[k] += $3 * $3; g[k] += $6; gg[k] += $6 * $6; c[k] += $13; w[k] += $14 }
  function sd(s, ss, n) { return n > 1 ? sqrt((ss - s * s / n) / (n - 1)) : 0 }
  END { print "label,n,angle_mean_deg,angle_sd_deg,geometric_mean_deg,geometric_sd_deg,cpu_mean_s,wall_mean_s"
        for (i = 1; i <= m; i++) { k = order[i]
          printf "%s,%d,%.2f,%.2f,%.2f,%.2f,%.0f,%.0f\n", k, n[k], a[k] / n[k], sd(a[k], aa[k], n[k]),
                 g[k] / n[k], sd(g[k], gg[k], n[k]), c[k] / n[k], w[k] / n[k] } }' "$runs" >"$out/summary.csv"
column -s, -t "$out/summary.csv"

# Paired against the first point: per seed the difference of the image angle (and of the geometric
# angle) from the first point's pile at the same seed, then their mean, sd and standard error. The
# seeds share the insertion's random numbers, so the difference carries less scatter than two means.
first=$(head -n 1 <<<"$points" | awk '{ print $1 }')
awk -F, -v base="$first" 'NR == 1 { next }
  { gsub(/"/, "", $1); a[$1 "," $2] = $3; g[$1 "," $2] = $6; if (!($1 in seen)) { seen[$1] = 1; order[++m] = $1 }
    seeds[$2] = 1 }
  function sd(s, ss, n) { return n > 1 ? sqrt((ss - s * s / n) / (n - 1)) : 0 }
  END { print "label,base,n,difference_mean_deg,difference_sd_deg,difference_se_deg,geometric_difference_mean_deg"
        for (i = 1; i <= m; i++) { k = order[i]; if (k == base) continue
          n = 0; s = 0; ss = 0; gs = 0
          for (seed in seeds) if ((k "," seed) in a && (base "," seed) in a) {
            d = a[k "," seed] - a[base "," seed]; n++; s += d; ss += d * d; gs += g[k "," seed] - g[base "," seed] }
          if (n == 0) continue
          printf "%s,%s,%d,%.2f,%.2f,%.2f,%.2f\n", k, base, n, s / n, sd(s, ss, n), sd(s, ss, n) / sqrt(n), gs / n } }' \
  "$runs" >"$out/paired.csv"
echo
column -s, -t "$out/paired.csv"
