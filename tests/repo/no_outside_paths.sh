#!/bin/sh
# Fails when a file of the repository refers to a path outside it: the old reference folder
# ("../shared/...", "shared/reference/..."), or an absolute path on one machine (/work/..., /root/...,
# /home/..., /shared/...). A clone must stand on its own: cite docs/hardware.md,
# docs/dynamixel-cm730-mx28.md §N, docs/darwin-op-model.md §N, docs/paper-notes.md instead, and write
# example paths as variables ($SHARED/sweep) or under /tmp.
#
#   no_outside_paths.sh [ROOT]     check the tracked files of ROOT (git ls-files; every file but build
#                                  folders when ROOT is not a git checkout); default: this repository
#   no_outside_paths.sh --self-test   show that the check finds such a path and passes a clean tree
#
# Exit 0: none found. Exit 1: one line per hit (FILE:LINE: text), then a summary line.
set -eu

# An absolute path must start the word: "$payload/root/etc" is a relative path, "/root/x" is not.
pattern='(\.\./shared|shared/reference|(^|[^A-Za-z0-9_.$}/-])/(work|root|home|shared)/)'
here=tests/repo/   # this check and its README name the patterns: not checked

check() {
  cd "$1"
  if git rev-parse --is-inside-work-tree >/dev/null 2>&1 && [ "$(git rev-parse --show-toplevel)" = "$(pwd -P)" ]; then
    list() { git ls-files -z; }
  else
    list() { find . \( -path ./.git -o -path ./build -o -path './build-*' \) -prune -o -type f -print0 | sed -z 's|^\./||'; }
  fi
  hits=$(list | grep -z -v "^$here" | xargs -0 -r grep -s -n -I -E -- "$pattern" || true)
  if [ -n "$hits" ]; then
    printf '%s\n' "$hits"
    echo "no_outside_paths: $(printf '%s\n' "$hits" | wc -l) line(s) refer to a path outside the repository (cite docs/ instead)"
    return 1
  fi
  echo "no_outside_paths: no file refers to a path outside the repository"
}

if [ "${1:-}" = "--self-test" ]; then
  dir=$(mktemp -d)
  trap 'rm -rf "$dir"' EXIT
  mkdir -p "$dir/src"
  printf '// payload: "$payload/root/etc/x", see docs/hardware.md\n' >"$dir/src/good.cpp"
  ( check "$dir" ) >/dev/null || { echo "self-test: a clean tree was refused"; exit 1; }
  for bad in '// see ../shared/reference/x.md §3' '# output in /work/main/build' 'cp a /root/x' 'E --out /shared/sweep'; do
    printf '%s\n' "$bad" >"$dir/src/bad.cpp"
    if ( check "$dir" ) >/dev/null; then echo "self-test: not caught: $bad"; exit 1; fi
  done
  echo "no_outside_paths --self-test: every kind of outside path is caught, a clean tree passes"
  exit 0
fi

check "${1:-$(dirname "$0")/../..}"
