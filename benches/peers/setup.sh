#!/usr/bin/env bash
# Creates benches/peers/.venv and installs the peer tools the project measures itself against.
# Not part of CI. Idempotent: an existing venv is reused, pip skips what is already satisfied.
# Each peer is installed on its own so that one failure does not block the others; failures
# are listed at the end and in .venv/peers-failed.txt (the scripts skip a peer that is absent).
set -u
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
venv="$here/.venv"
py="${PYTHON:-python3}"

if [ ! -x "$venv/bin/python" ]; then
    echo "setup: creating $venv"
    "$py" -m venv "$venv" || { echo "setup: python3 -m venv failed" >&2; exit 1; }
fi
vpy="$venv/bin/python"
"$vpy" -m pip install --quiet --upgrade pip >/dev/null 2>&1 || true

# requirements.txt pins the versions known to install here; one line per peer.
failed=()
while IFS= read -r line; do
    spec="${line%%#*}"
    spec="$(echo "$spec" | xargs)"
    [ -z "$spec" ] && continue
    if "$vpy" -m pip install --quiet "$spec"; then
        echo "setup: ok      $spec"
    else
        echo "setup: FAILED  $spec" >&2
        failed+=("$spec")
    fi
done < "$here/requirements.txt"

printf '%s\n' "${failed[@]:-}" | sed '/^$/d' > "$venv/peers-failed.txt"
if [ "${#failed[@]}" -gt 0 ]; then
    echo "setup: not installed: ${failed[*]} (see README.md for the known reasons)"
fi
"$vpy" -m pip list --format=freeze 2>/dev/null | grep -iE '^(roboticstoolbox-python|spatialmath-python|ruckig|toppra|python-fcl|pin|example-robot-data|numpy|scipy)==' || true
exit 0
