#!/usr/bin/env bash
# Regenerates docs/nodes.md from the node registry: `mesograph-cli nodes --markdown`.
# tests/cli/test_node_docs.cpp fails whenever the page and the registry differ.
#
#   scripts/gen-node-docs.sh [PATH/TO/mesograph-cli]
#
# The CLI defaults to $MG_CLI, else build/bin/mesograph-cli (run `make build` first).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cli="${1:-${MG_CLI:-$root/build/bin/mesograph-cli}}"
if [[ ! -x "$cli" ]]; then
    echo "gen-node-docs: no mesograph-cli at '$cli'; build it (make build) or pass its path" >&2
    exit 2
fi
out="$root/docs/nodes.md"
tmp="$(mktemp "$out.XXXXXX")"
trap 'rm -f "$tmp"' EXIT
"$cli" nodes --markdown >"$tmp"
chmod 644 "$tmp"
mv "$tmp" "$out"
trap - EXIT
echo "wrote $out ($(grep -c '^### ' "$out") node types)"
