#!/usr/bin/env bash
# Lays out every C++ source of the project as .clang-format says (clang-format 14, Debian's
# clang-format package, installed by scripts/setup.sh).
#   scripts/format.sh            rewrites the files in place
#   scripts/format.sh --check    changes nothing; names each file that differs and fails (ctest's
#                                Style.ClangFormat runs this)
set -euo pipefail
cd "$(dirname "$0")/.."
fmt=$(command -v clang-format-14 || command -v clang-format || true)
if [[ -z "$fmt" ]]; then
  echo "format: clang-format is not installed (scripts/setup.sh --deps-only installs it)" >&2
  exit 2
fi
mapfile -t files < <(find apps modules tests notebooks_cpp \( -name '*.cc' -o -name '*.h' \) -type f | sort)
if [[ "${1:-}" == "--check" ]]; then
  # One clang-format per half of the files, side by side; each difference is reported as
  # "FILE:LINE:COL: error: code should be clang-formatted".
  report=$(printf '%s\0' "${files[@]}" | xargs -0 -n $(((${#files[@]} + 1) / 2)) -P 2 "$fmt" --dry-run -Werror 2>&1 || true)
  mapfile -t bad < <(grep -o '^[^:]*:[0-9]*:[0-9]*: error' <<< "$report" | cut -d: -f1 | sort -u)
  if ((${#bad[@]})); then
    echo "format: ${#bad[@]} of ${#files[@]} files differ from .clang-format (scripts/format.sh rewrites them):" >&2
    printf '  %s\n' "${bad[@]}" >&2
    exit 1
  fi
  if [[ -n "$report" ]]; then
    echo "format: clang-format failed: $report" >&2
    exit 1
  fi
  echo "format: all ${#files[@]} files as .clang-format lays them out"
else
  "$fmt" -i "${files[@]}"
  echo "format: ${#files[@]} files laid out"
fi
