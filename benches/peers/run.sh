#!/usr/bin/env bash
# One command for the whole peer comparison: venv + peers, reference data, peer timings,
# our criterion benches (when there are any), and the two side by side.
# Usage: bash benches/peers/run.sh [--no-cargo]   (not part of CI; needs PyPI access the first time)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
py="$here/.venv/bin/python"

bash "$here/setup.sh"
echo "== make_data.py"
"$py" "$here/make_data.py"
echo "== timings.py"
"$py" "$here/timings.py"
echo "== solvespace_peer.py (LM-GEO situations: lm-geo/tests/data/solvespace.json, SOLVESPACE.md)"
if "$py" -c "import python_solvespace" 2>/dev/null; then
    "$py" "$here/solvespace_peer.py" --check --time
else
    echo "run.sh: python-solvespace is not installed (see setup.sh's output): skipped" >&2
fi

if [ "${1:-}" != "--no-cargo" ]; then
    shopt -s nullglob
    benches=("$repo"/benches/benches/*.rs)
    if [ "${#benches[@]}" -gt 0 ] && grep -q '^\[\[bench\]\]' "$repo/benches/Cargo.toml"; then
        echo "== cargo bench -p lm-benches (${#benches[@]} bench files)"
        (cd "$repo" && cargo bench -p lm-benches) || echo "run.sh: cargo bench failed; comparing what exists" >&2
    else
        echo "== no criterion benches yet (benches/benches/*.rs with [[bench]] entries): peers only"
    fi
fi
echo "== side by side"
"$py" "$here/compare.py"
