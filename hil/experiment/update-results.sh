#!/usr/bin/env bash
# Regenerates docs/results/ (the paper's figures and the push-recovery benchmark) and docs/results.md
# from this checkout: builds, runs darwin-experiment paper and push, and records the commit.
# About 20-40 min on a 2-core machine (the push sweep).
# Usage: hil/experiment/update-results.sh [--jobs N]      (BUILD_DIR=... to use another build tree)
#        hil/experiment/update-results.sh --docs-only     (rewrite docs/results.md from docs/results/)
set -euo pipefail
cd "$(dirname "$0")/../.."
jobs=$(nproc)
docs_only=0
if [[ "${1:-}" == "--jobs" ]]; then jobs=${2:?--jobs needs a number}; fi
if [[ "${1:-}" == "--docs-only" ]]; then docs_only=1; fi
build=${BUILD_DIR:-build/release}  # a build tree of this checkout
E=$build/hil/experiment/darwin-experiment
out=docs/results
paper_cmd="$E paper --out $out/paper"
push_cmd="$E push --jobs $jobs --out $out/push --cache build/push-cache"
if ((docs_only == 0)); then
  ./.ci/install-deps
  cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release > /dev/null
  cmake --build "$build" --target darwin-experiment darwin-sim darwin-walk
  dirty=$(git status --porcelain --untracked-files=no | grep -q . && echo " (with uncommitted changes)" || true)
  rm -rf "$out/paper" "$out/push"
  mkdir -p "$out"
  $paper_cmd > "$out/paper.txt"
  $push_cmd > /dev/null 2> "$out/push-progress.txt"
  rm -rf "$out/paper/runs" "$out/push/runs" "$out/push/cache"
  git rev-parse --short HEAD > "$out/commit.txt"
  echo "$dirty" >> "$out/commit.txt"
fi
commit=$(head -1 "$out/commit.txt")
dirty=$(sed -n 2p "$out/commit.txt")
wall=$(grep -o "in [0-9]* s wall time" "$out/push/push_summary.md" || true)
{
  echo "# Results"
  echo
  echo "Made at commit \`$commit\`$dirty by \`hil/experiment/update-results.sh\` on a $(nproc)-core machine (push sweep $wall)."
  echo "Every number and figure below comes from darwin-walk driving darwin-sim's ODE DARwIn-OP over a pty in"
  echo "lockstep, judged from the simulator's ground truth (hil/experiment/README.md says how)."
  echo
  echo "## The paper's figures"
  echo
  echo "\`\`\`sh"
  echo "$paper_cmd"
  echo "\`\`\`"
  echo
  # One figure per line ("PNG  title"); older outputs broke long titles over several lines.
  awk '/^docs\/results\// { if (l != "") print l; l = $0; next } { l = l "; " $0 } END { if (l != "") print l }' "$out/paper.txt" |
  while IFS= read -r line; do
    png=${line%%  *}
    title=${line#*  }
    echo "### ${title%%:*}"
    echo
    echo "${title#*: }"
    echo
    echo "![${title%%:*}](results/paper/$(basename "$png")) — data: [$(basename "${png%.png}").csv](results/paper/$(basename "${png%.png}").csv)"
    echo
  done
  echo "## Push recovery"
  echo
  echo "\`\`\`sh"
  echo "$push_cmd"
  echo "\`\`\`"
  echo
  echo "![push thresholds](results/push/push_thresholds.png)"
  echo
  cat "$out/push/push_summary.md"
  echo
  echo "Per cell (bracket, runs, tracking and COM jerk at the threshold): [push_thresholds.csv](results/push/push_thresholds.csv)."
} > docs/results.md
echo "update-results: docs/results.md and $out/ written (commit $commit$dirty)"
