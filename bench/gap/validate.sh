#!/bin/sh
# The full blind validation of the gap diagnosis (rules in bench/gap/validation.hpp): every
# effect of the catalogue at both strengths (each choice of a choice), on every lab test an effect
# touches (density, incline, repose, restitution, rolling) at --quick, against the whole catalogue
# as candidates, with three controls. Resumable: run it again with the same folder to finish or
# extend it. The figures it prints (top-1, top-2, confusion, false alarms, gap removed) are those of
# docs/validation.md.
#
#   bench/gap/validate.sh [OUT] [more `calbench gap validate` options]
#
# CALBENCH names the program (default: calbench on the PATH), JOBS the cases run at once (default
# 2), THREADS the OpenMP threads of each simulation (default 1). Runs under nice 15: it takes tens of
# minutes of CPU and should not disturb timing measurements on the same machine.
set -eu
out=${1:-gap-validation}
[ $# -gt 0 ] && shift
exec nice -n 15 "${CALBENCH:-calbench}" gap validate --quick --out "$out" --controls 3 \
  --jobs "${JOBS:-2}" --threads "${THREADS:-1}" "$@"
