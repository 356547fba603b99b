#!/usr/bin/env bash
# Regenerates docs/results/ (the paper's figures and the push-recovery benchmark) and docs/results.md
# from this checkout: builds, runs darwin-experiment paper and push, and records the commit.
# About 20-40 min on a 2-core machine (the push sweep). Usage: hil/experiment/update-results.sh [--jobs N]
set -euo pipefail
cd "$(dirname "$0")/../.."
jobs=$(nproc)
if [[ "${1:-}" == "--jobs" ]]; then jobs=${2:?--jobs needs a number}; fi
./.ci/install-deps
cmake -S . -B build/release -G Ninja -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build build/release --target darwin-experiment darwin-sim darwin-walk
E=build/release/hil/experiment/darwin-experiment
commit=$(git rev-parse --short HEAD)
dirty=$(git status --porcelain --untracked-files=no | grep -q . && echo " (with uncommitted changes)" || true)
out=docs/results
rm -rf "$out/paper" "$out/push"
mkdir -p "$out"
paper_cmd="$E paper --out $out/paper"
push_cmd="$E push --jobs $jobs --out $out/push --cache build/push-cache"
$paper_cmd > "$out/paper.txt"
$push_cmd > /dev/null 2> "$out/push-progress.txt"
rm -rf "$out/paper/runs" "$out/push/runs" "$out/push/cache"
{
  echo "# Results"
  echo
  echo "Made at commit \`$commit\`$dirty on $(date -u +%Y-%m-%d) by \`hil/experiment/update-results.sh\` (this machine: $(nproc) cores)."
  echo "Every number and figure below comes from darwin-walk driving darwin-sim's ODE DARwIn-OP over a pty in"
  echo "lockstep, judged from the simulator's ground truth (hil/experiment/README.md says how)."
  echo
  echo "## The paper's figures"
  echo
  echo "\`\`\`sh"
  echo "$paper_cmd"
  echo "\`\`\`"
  echo
  while IFS= read -r line; do
    png=${line%%  *}
    title=${line#*  }
    echo "### ${title%%:*}"
    echo
    echo "${title#*: }"
    echo
    echo "![${title%%:*}](results/paper/$(basename "$png")) — data: [$(basename "${png%.png}").csv](results/paper/$(basename "${png%.png}").csv)"
    echo
  done < "$out/paper.txt"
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
