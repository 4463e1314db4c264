#!/usr/bin/env bash
# Regenerate bags/: the four paper experiments through the node graph in lockstep, one bag each,
# and the metrics table their analysis gives. Usage: make bags (or bash scripts/make_bags.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
set +u
source scripts/env.sh
set -u
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
python -m ethd_tools.cli experiment --lockstep --all --out "$tmp"
for d in "$tmp"/fig*/; do
  name=$(basename "$d")
  rm -rf "bags/$name"
  mkdir -p "bags/$name"
  cp -r "$d/bag" "bags/$name/bag"
done
python -m ethd_tools.cli analyze bags/fig*/bag --out "$tmp/analysis" > /dev/null
cp "$tmp/analysis/metrics_table.md" bags/metrics_table.md
du -sh bags/fig*/bag
