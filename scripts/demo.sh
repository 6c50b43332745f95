#!/usr/bin/env bash
# The main job on the bundled default data, called by `make demo` after the build:
#   1. presets/leather-basic.mgraph: procedural leather heightfield and previews;
#   2. presets/leather-synthesis.mgraph: the full chain — procedural crack target, a source BTF
#      acquired from another crack pattern, constraint synthesis, rendered previews of the
#      synthesized BTF — and the same synthesis with `mesograph-cli synth`, which writes the
#      synthesized BTF itself (.mgbtf) and its coordinate map;
# then says where the results are.
# Usage: scripts/demo.sh [CLI] [OUT_DIR_OF_LEATHER_BASIC] [OUT_DIR_OF_LEATHER_SYNTHESIS]
set -euo pipefail
cli=${1:-build/bin/mesograph-cli}
out=${2:-out/leather-basic}
synth_out=${3:-$(dirname "$out")/leather-synthesis}
graph=presets/leather-basic.mgraph
synth_graph=presets/leather-synthesis.mgraph

start=$(date +%s)
mkdir -p "$out" "$synth_out"
echo "demo: evaluating $graph into $out/" >&2
"$cli" eval "$graph" -o "$out" --report "$out/report.json" > "$out/files.txt"

echo "demo: evaluating $synth_graph into $synth_out/ (acquisition + synthesis)" >&2
"$cli" eval "$synth_graph" -o "$synth_out" --report "$synth_out/report.json" \
  > "$synth_out/files.txt"
# The same synthesis from the command line, writing the synthesized BTF itself (.mgbtf, with
# its coordinate map): the source is re-acquired with the 13-direction sampling so that the
# file stays small (66 MB; with the preset's 81 x 81 directions it would be 2.6 GB). The
# synthesis' source side comes from the disk cache the graph filled, and the coordinates are
# the graph's (same heights, same seed). Albedo: the acquire command's default grey.
echo "demo: mesograph-cli synth -> $synth_out/leather-synthesis.mgbtf" >&2
"$cli" btf acquire --height "$synth_out/leather-synthesis_source_height.exr" --depth 6 \
  --roughness 0.45 --specular 0.05 --sampling small -o "$synth_out/source-small.mgbtf" 2> /dev/null
"$cli" synth "$synth_out/source-small.mgbtf" "$synth_out/leather-synthesis_target_height.exr" \
  -o "$synth_out/leather-synthesis.mgbtf" --coords "$synth_out/leather-synthesis_coords.exr" \
  --source-height "$synth_out/leather-synthesis_source_height.exr" --feature-scale 6 \
  >> "$synth_out/files.txt"
echo "$synth_out/source-small.mgbtf" >> "$synth_out/files.txt"
seconds=$(( $(date +%s) - start ))

echo
echo "MesoGraph demo finished in ${seconds} s. Files written:"
for dir in "$out" "$synth_out"; do
  while read -r f; do
    [ -n "$f" ] && printf '  %s\n' "$f"
  done < "$dir/files.txt"
  printf '  %s\n' "$dir/report.json"
done
echo "Open the PNG previews with any image viewer, the EXR files with an HDR viewer, the"
echo "synthesized BTF with '$cli btf info|slice|sample', or a graph in the editor:"
echo "  build/bin/mesograph $graph"
echo "  build/bin/mesograph $synth_graph"
