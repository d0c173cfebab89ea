#!/usr/bin/env bash
# The standing peer check of the repose test: the same cylinder-lifting scene (Liu et al., cotton stalk
# DEM calibration, open access, sections 2.4.1-2.4.2) run by calbench and by LIGGGHTS 3.8
# (`apt-get install liggghts`), both piles measured by calbench's own cameras and image pipeline, and
# the cost of each pile, from the same invocation (so the CPU ratio is measured on the same machine
# at the same time; on a shared machine compare only the ratio).
#
#   bench/peers/compare_repose.sh [-x CALBENCH] [-o OUT] [-s "1 2"] [-c "off on"] [-f] [-- --set KEY=VALUE ...]
#
# The scene is the one LIGGGHTS can be given (`calbench peer export liggghts`, whose header lists what
# it does not reproduce): bare steel floor, fixed phase times, the cylinder as one STL mesh, rolling
# friction by LIGGGHTS's cdt, which calbench runs as `contact.rolling = liggghts_cdt`:
#   --set apparatus.chassis=none --set procedure.rest_ends_phases=false --set apparatus.lifted_cylinder=mesh
#   --set contact.rolling=liggghts_cdt
# Cases: "off" (rolling friction 0 on both pairs) and "on" (the config's coefficients). --quick scene
# (300 stalks, E = 2e6 Pa) unless -f (default fidelity: 700 stalks; LIGGGHTS's factory may fit fewer,
# its count is reported). Extra arguments after -- go to both codes' scene (e.g. --set particles.count=500;
# not [views] or [measurement]: LIGGGHTS's pile is measured with the config's views).
# OUT gets CASE/seedS/{calbench,liggghts}/ and summary.csv (one line per pile) and prints a table:
# per case the mean and sd of each code's image angle, their difference and whether it lies within
# 2 sigma (Welch), and the CPU seconds per pile of each.
set -euo pipefail

calbench=${CALBENCH:-calbench}
out=repose_peer
seeds="1 2"
cases="off on"
quick=--quick
while getopts "x:o:s:c:fh" option; do
  case $option in
    x) calbench=$OPTARG ;;
    o) out=$OPTARG ;;
    s) seeds=$OPTARG ;;
    c) cases=$OPTARG ;;
    f) quick="" ;;
    *) sed -n '2,21p' "$0"; exit 2 ;;
  esac
done
shift $((OPTIND - 1))
[[ ${1:-} == -- ]] && shift
extra=("$@")
command -v liggghts >/dev/null || { echo "compare_repose: liggghts not found (apt-get install liggghts)" >&2; exit 2; }
command -v jq >/dev/null || { echo "compare_repose: jq not found (apt-get install jq)" >&2; exit 2; }
calbench=$(command -v "$calbench" || echo "$calbench")
[[ -x $calbench ]] || { echo "compare_repose: $calbench is not an executable calbench" >&2; exit 2; }
mkdir -p "$out"
out=$(cd "$out" && pwd)

scene=(--set apparatus.chassis=none --set procedure.rest_ends_phases=false --set apparatus.lifted_cylinder=mesh
       --set contact.rolling=liggghts_cdt)
case_sets() {
  case $1 in
    off) echo "--set contact.stalk_stalk.rolling_friction=0 --set contact.stalk_steel.rolling_friction=0" ;;
    on) echo "" ;;
    *) echo "compare_repose: unknown case '$1' (expected off or on)" >&2; exit 2 ;;
  esac
}
cpu_of() {  # user + system seconds of a /usr/bin/time -f "%U %S %e" file
  awk 'END {print $1 + $2}' "$1"
}

summary=$out/summary.csv
echo "case,seed,code,angle_deg,plus_x_deg,plus_y_deg,geometric_deg,stalks,cpu_s,wall_s" >"$summary"
for c in $cases; do
  read -r -a sets <<<"$(case_sets "$c")"
  for s in $seeds; do
    dir=$out/$c/seed$s
    mkdir -p "$dir"
    args=($quick --seed "$s" "${scene[@]}" "${sets[@]}" "${extra[@]}")
    # calbench
    if [[ ! -f $dir/calbench/result.json ]]; then
      echo "compare_repose: $c seed $s: calbench" >&2
      /usr/bin/time -f "%U %S %e" -o "$dir/calbench.time" \
        "$calbench" run repose "${args[@]}" --threads 1 --set repeats=1 --json --out "$dir/calbench" \
        >"$dir/calbench.json" 2>"$dir/calbench.err"
    fi
    r=$dir/calbench/result.json
    jq -r --arg c "$c" --arg s "$s" --arg cpu "$(cpu_of "$dir/calbench.time")" --arg wall "$(awk 'END {print $3}' "$dir/calbench.time")" \
      '[$c, $s, "calbench", .mean, .details.repeats[0].views[0].angle_deg, .details.repeats[0].views[1].angle_deg,
        .details.repeats[0].geometric.angle_deg, .details.repeats[0].stalks_in_pile, $cpu, $wall] | @csv' "$r" |
      tr -d '"' >>"$summary"
    # LIGGGHTS
    if [[ ! -f $dir/liggghts/pile.json ]]; then
      echo "compare_repose: $c seed $s: LIGGGHTS" >&2
      "$calbench" peer export liggghts repose "${args[@]}" --out "$dir/liggghts" >/dev/null
      (cd "$dir/liggghts" && /usr/bin/time -f "%U %S %e" -o ../liggghts.time liggghts -in in.repose -log log.liggghts \
        >/dev/null 2>../liggghts.err)
      "$calbench" pile measure "$dir/liggghts/final.dump" --format liggghts $quick --out "$dir/liggghts/measured" \
        --json >"$dir/liggghts/pile.json"
    fi
    stalks=$(grep -o "CALBENCH lifted: [0-9]* stalks" "$dir/liggghts/log.liggghts" | awk '{print $3}' | tail -1)
    jq -r --arg c "$c" --arg s "$s" --arg n "${stalks:-}" --arg cpu "$(cpu_of "$dir/liggghts.time")" \
      --arg wall "$(awk 'END {print $3}' "$dir/liggghts.time")" \
      '[$c, $s, "liggghts", .angle_deg, .views["+X"], .views["+Y"], .geometric_deg, $n, $cpu, $wall] | @csv' \
      "$dir/liggghts/pile.json" | tr -d '"' >>"$summary"
  done
done

python3 - "$summary" <<'EOF'
import csv, math, sys
rows = list(csv.DictReader(open(sys.argv[1])))
def stats(v):
    n = len(v); m = sum(v) / n
    sd = math.sqrt(sum((x - m) ** 2 for x in v) / (n - 1)) if n > 1 else float("nan")
    return n, m, sd
print(f"{'case':<5} {'seed':>4} | {'calbench [deg]':>14} {'LIGGGHTS [deg]':>14} | {'CPU calbench [s]':>16} {'CPU LIGGGHTS [s]':>16} {'ratio':>6}")
cases = []
for r in rows:
    if r["case"] not in cases: cases.append(r["case"])
for c in cases:
    mine = [r for r in rows if r["case"] == c and r["code"] == "calbench"]
    peer = [r for r in rows if r["case"] == c and r["code"] == "liggghts"]
    for a, b in zip(mine, peer):
        ratio = float(b["cpu_s"]) / float(a["cpu_s"]) if float(a["cpu_s"]) > 0 else float("nan")
        print(f"{c:<5} {a['seed']:>4} | {float(a['angle_deg']):14.2f} {float(b['angle_deg']):14.2f} | "
              f"{float(a['cpu_s']):16.1f} {float(b['cpu_s']):16.1f} {ratio:6.2f}")
    na, ma, sa = stats([float(r["angle_deg"]) for r in mine])
    nb, mb, sb = stats([float(r["angle_deg"]) for r in peer])
    se = math.sqrt(sa * sa / na + sb * sb / nb) if na > 1 and nb > 1 else float("nan")
    verdict = "n/a (one pile each)" if math.isnan(se) else ("within 2 sigma" if abs(ma - mb) <= 2 * se else "NOT within 2 sigma")
    cpu_a = sum(float(r["cpu_s"]) for r in mine) / na
    cpu_b = sum(float(r["cpu_s"]) for r in peer) / nb
    print(f"{c:<5} mean | {ma:8.2f} +- {sa:4.2f} {mb:8.2f} +- {sb:4.2f} | difference {ma - mb:+.2f} (2 sigma {2 * se:.2f}): {verdict}; "
          f"CPU per pile {cpu_a:.1f} s against {cpu_b:.1f} s, LIGGGHTS / calbench {cpu_b / cpu_a:.2f} (same run)")
EOF
