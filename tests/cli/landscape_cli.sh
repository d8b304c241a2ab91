#!/usr/bin/env bash
# vrcm landscape: CSV over the whole alpha-beta grid, heat map and sweep PNGs, written without
# an X display (the command selects Qt's offscreen platform itself).
. "$(dirname "$0")/lib.bash"
png_size() { python3 -c "import struct,sys; d=open(sys.argv[1],'rb').read(24); assert d[:8]==b'\x89PNG\r\n\x1a\n'; print(*struct.unpack('>II', d[16:24]))" "$1"; }

out=$(cd "$tmp" && env -u DISPLAY -u QT_QPA_PLATFORM "$vrcm" landscape --scenario table1-set1 --step 5) || fail "landscape exited $?"
for f in landscape-table1-set1-cross.csv landscape-table1-set1-cross.png landscape-table1-set1-cross-sweep.png; do
  [ -s "$tmp/$f" ] || fail "missing $f"
done
[ "$(wc -l < "$tmp/landscape-table1-set1-cross.csv")" -eq $((73 * 73 + 1)) ] || fail "CSV rows"
[ "$(png_size "$tmp/landscape-table1-set1-cross.png")" = "1100 820" ] || fail "heat map size"
[ "$(png_size "$tmp/landscape-table1-set1-cross-sweep.png")" = "1100 720" ] || fail "sweep size"
# The cross product's four minima: two good, two wrong-way.
[ "$(grep -c 'wrong way' <<<"$out")" -eq 2 ] || fail "expected two wrong-way minima: $out"
[ "$(grep -c '^  alpha' <<<"$out")" -eq 4 ] || fail "expected four minima: $out"

out=$("$vrcm" landscape --scenario skewed --heuristic distance --csv "$tmp/d.csv" --png "$tmp/d.png" --sweep-png "$tmp/s.png") || fail "distance exited $?"
head -1 "$tmp/d.csv" | grep -q "^alpha_deg,beta_deg,d_normal_mm,wrong_way,d_mm$" || fail "distance CSV header"
[ -s "$tmp/d.png" ] && [ -s "$tmp/s.png" ] || fail "distance PNGs"
echo "landscape_cli: ok"
