#!/bin/sh
# Reproduces three.module.min.js and THREE-LICENSE from package-lock.json
# (npm ci checks the tarball's integrity against the lockfile). Run from
# anywhere; needs npm and the registry. docs/decisions-replay.md.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cp "$here/package.json" "$here/package-lock.json" "$work/"
(cd "$work" && npm ci --ignore-scripts --no-audit --no-fund >/dev/null)
cp "$work/node_modules/three/build/three.module.min.js" "$here/three.module.min.js"
cp "$work/node_modules/three/LICENSE" "$here/THREE-LICENSE"
echo "three $(node -p "require('$work/node_modules/three/package.json').version") vendored"
