#!/usr/bin/env bash
# The main job on the bundled default data: evaluate presets/leather-basic.mgraph with the CLI
# and say where the results are. Called by `make demo` after the build.
set -euo pipefail
cli=${1:-build/bin/mesograph-cli}
out=${2:-out/leather-basic}
graph=presets/leather-basic.mgraph

mkdir -p "$out"
echo "demo: evaluating $graph into $out/" >&2
"$cli" eval "$graph" -o "$out" --report "$out/report.json" > "$out/files.txt"
echo
echo "MesoGraph demo finished. Files written:"
while read -r f; do
  [ -n "$f" ] && printf '  %s\n' "$f"
done < "$out/files.txt"
printf '  %s\n' "$out/report.json"
echo "Open the PNG previews with any image viewer, the EXR files with an HDR viewer, or the"
echo "graph itself in the editor: build/bin/mesograph $graph"
