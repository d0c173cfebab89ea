#!/bin/sh
# Checks the #include lines of a source tree against its layering rules (cmake/layering.rules):
#   check_layering.sh ROOT [RULES]
# Prints one line per include that breaks a rule, FILE:LINE: the include and the rule it breaks, and
# exits 1 if there is any; exits 0 with a one-line count otherwise, and 2 on bad usage.
set -eu
if [ $# -lt 1 ] || [ $# -gt 2 ]; then
  echo "usage: check_layering.sh ROOT [RULES]" >&2
  exit 2
fi
root=$1
rules=${2:-$(cd "$(dirname "$0")" && pwd)/layering.rules}
[ -d "$root" ] || { echo "check_layering.sh: no folder '$root'" >&2; exit 2; }
[ -r "$rules" ] || { echo "check_layering.sh: cannot read the rules '$rules'" >&2; exit 2; }
cd "$root"

# The ruled folders that exist in this tree.
folders=$(awk '!/^[[:space:]]*#/ && NF { sub(":.*", "", $0); print $0 }' "$rules" | while read -r f; do
  [ -d "$f" ] && printf '%s\n' "$f"
done | sort -u)
[ -n "$folders" ] || { echo "check_layering.sh: none of the ruled folders is in '$root'" >&2; exit 2; }

# Every include line of every C++ file below them (a file below two ruled folders is listed once).
# shellcheck disable=SC2086
find $folders -type f \( -name '*.cpp' -o -name '*.hpp' -o -name '*.h' -o -name '*.cc' -o -name '*.hpp.in' \) |
  sort -u > "${TMPDIR:-/tmp}/check_layering.$$"
count=$(wc -l < "${TMPDIR:-/tmp}/check_layering.$$")
status=0
tr '\n' '\0' < "${TMPDIR:-/tmp}/check_layering.$$" |
  xargs -0 grep -nH -E '^[[:space:]]*#[[:space:]]*include[[:space:]]*[<"]' /dev/null |
  awk -v rules="$rules" -v files="$count" '
    BEGIN {
      while ((getline line < rules) > 0) {
        if (line ~ /^[[:space:]]*#/ || line !~ /:/) continue
        folder = line; sub(/:.*/, "", folder)
        list = line; sub(/^[^:]*:/, "", list)
        allowed[folder] = list
        n = split(folder, part, "/"); top[part[1]] = 1
        m = split(list, name, /[[:space:]]+/)
        for (i = 1; i <= m; ++i) if (name[i] != "") top[name[i]] = 1
      }
      bad = 0
    }
    # Drops "." and resolves ".." in a path relative to the tree.
    function normal(path,    n, part, out, k, i) {
      n = split(path, part, "/"); k = 0
      for (i = 1; i <= n; ++i) {
        if (part[i] == "" || part[i] == ".") continue
        if (part[i] == "..") { if (k > 0) --k; else out[++k] = ".."; continue }
        out[++k] = part[i]
      }
      path = ""
      for (i = 1; i <= k; ++i) path = path (i > 1 ? "/" : "") out[i]
      return path
    }
    {
      # FILE:LINE:TEXT (a path of the tree has no colon).
      file = $0; sub(/:.*/, "", file); sub(/^\.\//, "", file)
      rest = $0; sub(/^[^:]*:/, "", rest)
      line = rest; sub(/:.*/, "", line)
      text = rest; sub(/^[^:]*:/, "", text)
      inc = text; sub(/^[^<"]*[<"]/, "", inc); sub(/[>"].*$/, "", inc)
      if (inc ~ /(^|\/)\.\.(\/|$)/) {  # relative to the including file
        dir = file; sub(/\/[^\/]*$/, "", dir)
        inc = normal(dir "/" inc)
      }
      first = inc; sub(/\/.*/, "", first)
      if (!(first in top) || inc !~ /\//) next  # a library header, or one beside the file
      # The longest ruled folder the file lies in.
      rule = ""
      for (f in allowed)
        if ((file == f || index(file, f "/") == 1) && length(f) > length(rule)) rule = f
      if (rule == "") next
      own = rule; sub(/\/.*/, "", own)
      if (first == own) next
      ok = 0
      m = split(allowed[rule], name, /[[:space:]]+/)
      for (i = 1; i <= m; ++i) if (name[i] == first) ok = 1
      if (ok) next
      may = own "/"
      for (i = 1; i <= m; ++i) if (name[i] != "") may = may ", " name[i] "/"
      printf "%s:%s: includes \"%s\": %s/ may include only %s (cmake/layering.rules)\n", file, line, inc, rule, may
      ++bad
    }
    END {
      if (bad) { printf "layering: %d include(s) break the rules, in %d files checked\n", bad, files; exit 1 }
      printf "layering: %d files checked, every include follows the rules\n", files
    }' || status=$?
rm -f "${TMPDIR:-/tmp}/check_layering.$$"
exit "$status"
