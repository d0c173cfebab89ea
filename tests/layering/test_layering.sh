#!/bin/sh
# The layering check (cmake/check_layering.sh with cmake/layering.rules), as a test:
#   test_layering.sh SOURCE_DIR
# 1. On a small tree written here with one bad include per rule kind (and good ones beside them),
#    the checker fails and names each bad include by file, line and rule, and nothing else.
# 2. On the project's own tree it passes.
set -u
source_dir=${1:?usage: test_layering.sh SOURCE_DIR}
checker=$source_dir/cmake/check_layering.sh
rules=$source_dir/cmake/layering.rules
tree=$(mktemp -d "${TMPDIR:-/tmp}/calbench_layering.XXXXXX")
trap 'rm -rf "$tree"' EXIT
failures=0
fail() { echo "FAILED: $*"; failures=$((failures + 1)); }

mkdir -p "$tree/dem/contact" "$tree/imaging" "$tree/calibration" "$tree/bench/lab" "$tree/common" \
         "$tree/tests/dem" "$tree/tools"
# Allowed: own folder, common/, a library, a header beside the file, a commented-out line.
cat > "$tree/dem/contact/good.hpp" <<'X'
#pragma once
#include <Eigen/Dense>
#include "dem/simulation.hpp"
#include "common/parameter.hpp"
#include "helpers.hpp"
// #include "bench/lab/lab_test.hpp" is not an include
X
# Bad: dem/ includes bench/ (line 3) and, indented with a space after '#', imaging/ (line 4).
cat > "$tree/dem/contact/bad.cpp" <<'X'
#include "dem/contact/good.hpp"
#include <vector>
#include "bench/lab/lab_test.hpp"
  #  include <imaging/repose_image.hpp>
X
# Bad: imaging/ includes dem/ (line 2).
cat > "$tree/imaging/bad.hpp" <<'X'
#include "imaging/parameter.hpp"
#include "dem/simulation.hpp"
X
# Bad: calibration/ reaches bench/ through a relative path (line 1).
cat > "$tree/calibration/evaluator.cpp" <<'X'
#include "../bench/lab/lab_test.hpp"
#include "calibration/evaluator.hpp"
X
# Allowed: bench/ uses every folder.
cat > "$tree/bench/lab/ok.cpp" <<'X'
#include "dem/simulation.hpp"
#include "imaging/repose_image.hpp"
#include "calibration/design.hpp"
X
# Bad: common/ includes dem/ (line 1); a dem test includes bench/ (line 2).
printf '#include "dem/parameter.hpp"\n' > "$tree/common/bad.hpp"
printf '#include "tests/support/run_command.hpp"\n#include "bench/io/files.hpp"\n' > "$tree/tests/dem/test_bad.cpp"
# Not ruled: a folder the rules do not name.
printf '#include "bench/lab/lab_test.hpp"\n' > "$tree/tools/anything.cpp"

out=$(sh "$checker" "$tree" "$rules" 2>&1)
status=$?
echo "$out"
[ "$status" -eq 1 ] || fail "the checker exited $status on the bad tree, expected 1"
expect() {
  printf '%s\n' "$out" | grep -F -x -q -- "$1" || fail "missing: $1"
}
expect 'dem/contact/bad.cpp:3: includes "bench/lab/lab_test.hpp": dem/ may include only dem/, common/ (cmake/layering.rules)'
expect 'dem/contact/bad.cpp:4: includes "imaging/repose_image.hpp": dem/ may include only dem/, common/ (cmake/layering.rules)'
expect 'imaging/bad.hpp:2: includes "dem/simulation.hpp": imaging/ may include only imaging/, common/ (cmake/layering.rules)'
expect 'calibration/evaluator.cpp:1: includes "bench/lab/lab_test.hpp": calibration/ may include only calibration/, common/ (cmake/layering.rules)'
expect 'common/bad.hpp:1: includes "dem/parameter.hpp": common/ may include only common/ (cmake/layering.rules)'
expect 'tests/dem/test_bad.cpp:2: includes "bench/io/files.hpp": tests/dem/ may include only tests/, common/, dem/ (cmake/layering.rules)'
expect 'layering: 6 include(s) break the rules, in 7 files checked'
# Nothing else: the good includes, the comment and the unruled folder are not reported.
[ "$(printf '%s\n' "$out" | grep -c 'includes "')" -eq 6 ] || fail "reported other includes than the 6 bad ones"

out=$(sh "$checker" "$source_dir" "$rules" 2>&1)
status=$?
echo "$out"
[ "$status" -eq 0 ] || fail "the project's own tree breaks the layering (exit $status)"

[ "$failures" -eq 0 ] && echo "layering test passed"
exit "$failures"
