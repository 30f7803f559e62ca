#!/usr/bin/env bash
# Longest functions in C++ sources (a STYLE.md check: no function over ~100 lines).
# usage: scripts/function_lengths.sh [-n TOP] PATH...   (files or folders; .cpp/.hpp)
# Prints "lines  file:first-last  name", longest first. Lines are counted from a
# function's first line to its closing brace (Universal Ctags' `end:` field), comments and
# blank lines included; lambdas count inside the function that holds them, not on their own.
set -euo pipefail
top=15
if [ "${1:-}" = "-n" ]; then top=$2; shift 2; fi
[ $# -gt 0 ] || { echo "usage: $0 [-n TOP] PATH..." >&2; exit 2; }
command -v ctags >/dev/null || { echo "$0: needs Universal Ctags (Debian universal-ctags)" >&2; exit 2; }
ctags -R --languages=C++ --langmap=C++:+.hpp --c++-kinds=f --fields=+ne --extras=+q -o - "$@" |
  awk -F'\t' '
    $1 ~ /^__anon/ { next }          # lambdas
    {
      line = ""; end = ""; scope = ""
      for (i = 4; i <= NF; ++i) {
        if ($i ~ /^line:/) line = substr($i, 6)
        else if ($i ~ /^end:/) end = substr($i, 5)
        else if ($i ~ /^(class|struct|namespace):/) { scope = $i; sub(/^[a-z]+:/, "", scope) }
      }
      if (line == "" || end == "") next
      name = $1
      if (index(name, "::") == 0 && scope != "") name = scope "::" name
      key = $2 ":" line
      if (key in seen) next            # --extras=+q lists qualified and plain names
      seen[key] = 1
      printf "%5d  %s:%d-%d  %s\n", end - line + 1, $2, line, end, name
    }' | sort -k1,1nr -k2 | head -n "$top"
