#!/usr/bin/env bash
# Fails if any tracked C++ file differs from the project's .clang-format style.
set -euo pipefail
cd "$(dirname "$0")/.."
files=$( (git ls-files -co --exclude-standard '*.cpp' '*.h' '*.hpp' 2>/dev/null || true) | grep -v '^build')
[ -z "$files" ] && exit 0
bad=()
for f in $files; do
  [ -f "$f" ] && ! clang-format --dry-run -Werror "$f" >/dev/null 2>&1 && bad+=("$f")
done
if [ ${#bad[@]} -gt 0 ]; then
  echo "format: these files differ from .clang-format (run: clang-format -i FILE):" >&2
  printf '  %s\n' "${bad[@]}" >&2
  exit 1
fi
