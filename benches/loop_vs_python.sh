#!/usr/bin/env bash
# A whole `lm run` of a 20-million-iteration integer loop against CPython
# running the same loop. Uses hyperfine when installed, else the best of 5
# runs of /usr/bin/time. Run from anywhere: benches/loop_vs_python.sh
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cargo build --release -q -p lm --manifest-path "$root/Cargo.toml"
lm="$root/target/release/lm"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cat > "$work/loop.lm" <<'LM'
PROGRAMME BOUCLE;
ENTIER I, S;
DEBUT
S := 0;
POUR I := 1 JUSQUA 20000000 FAIRE
  S := S + I - 2*(I/3);
FINFAIRE;
ECRIRE S;
FIN;
LM
cat > "$work/loop.py" <<'PY'
s = 0
for i in range(1, 20000001):
    s += i - 2*(i//3)
print(s)
PY
a="$("$lm" run "$work/loop.lm")"
b="$(python3 "$work/loop.py")"
[ "$a" = "$b" ] || { echo "results differ: lm $a, python $b"; exit 1; }
echo "both print $a"
if command -v hyperfine >/dev/null; then
  hyperfine --warmup 1 -N "$lm run $work/loop.lm" "python3 $work/loop.py"
  exit 0
fi
best() { # best wall and user seconds of 5 runs
  local bw=999 bu=999
  for _ in 1 2 3 4 5; do
    read -r w u < <( { /usr/bin/time -f "%e %U" "$@" >/dev/null; } 2>&1 )
    bw=$(python3 -c "print(min($bw,$w))"); bu=$(python3 -c "print(min($bu,$u))")
  done
  echo "$bw $bu"
}
read -r lw lu < <(best "$lm" run "$work/loop.lm")
read -r pw pu < <(best python3 "$work/loop.py")
printf '%-28s %10s %10s\n' "" "wall [s]" "user [s]"
printf '%-28s %10s %10s\n' "lm run loop.lm" "$lw" "$lu"
printf '%-28s %10s %10s\n' "python3 loop.py" "$pw" "$pu"
python3 -c "print('speed-up (wall): %.1fx   (user): %.1fx' % ($pw/$lw, $pu/$lu))"
