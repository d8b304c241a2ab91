#!/usr/bin/env bash
# vrcm landscape: CSV over the whole alpha-beta grid, heat map and sweep PNGs, written without
# an X display (the command selects Qt's offscreen platform itself).
. "$(dirname "$0")/lib.bash"
png_size() { python3 -c "import struct,sys; d=open(sys.argv[1],'rb').read(24); assert d[:8]==b'\x89PNG\r\n\x1a\n'; print(*struct.unpack('>II', d[16:24]))" "$1"; }

out=$(cd "$tmp" && env -u DISPLAY -u QT_QPA_PLATFORM "$vrcm" landscape --scenario table1-set1 --step 5) || fail "landscape exited $?"
for f in landscape-table1-set1-cross.csv landscape-table1-set1-cross.png landscape-table1-set1-cross-sweep.png \
         landscape-table1-set1-cross-sweep.csv; do
  [ -s "$tmp/$f" ] || fail "missing $f"
done
[ "$(wc -l < "$tmp/landscape-table1-set1-cross.csv")" -eq $((73 * 73 + 1)) ] || fail "CSV rows"
[ "$(png_size "$tmp/landscape-table1-set1-cross.png")" = "1100 820" ] || fail "heat map size"
[ "$(png_size "$tmp/landscape-table1-set1-cross-sweep.png")" = "1100 720" ] || fail "sweep size"
# The cross product's four minima: two good, two wrong-way.
[ "$(grep -c 'wrong way' <<<"$out")" -eq 2 ] || fail "expected two wrong-way minima: $out"
[ "$(grep -c '^  alpha' <<<"$out")" -eq 4 ] || fail "expected four minima: $out"
# Figure 5's sweeps: per sweep one right-way minimum, printed with the article's value, and one
# wrong-way minimum that is flagged, never called the minimum; the CSV holds the same values.
sw="$tmp/landscape-table1-set1-cross-sweep.csv"
head -1 "$sw" | grep -q "^alpha_deg,beta_deg,cross_normalised,wrong_way,local_min$" || fail "sweep CSV header"
[ "$(wc -l < "$sw")" -eq $((2 * 1441 + 1)) ] || fail "sweep CSV rows"
for beta in 5 50; do
  right=$(awk -F, -v b=$beta '$2==b && $5==1' "$sw")
  wrong=$(awk -F, -v b=$beta '$2==b && $5==-1' "$sw")
  [ "$(wc -l <<<"$right")" -eq 1 ] && [ -n "$right" ] || fail "beta $beta: one right-way minimum expected: $right"
  [ "$(wc -l <<<"$wrong")" -eq 1 ] && [ -n "$wrong" ] || fail "beta $beta: one wrong-way minimum expected: $wrong"
  [ "$(cut -d, -f4 <<<"$right")" = 0 ] && [ "$(cut -d, -f4 <<<"$wrong")" = 1 ] || fail "beta $beta: wrong_way flags"
  # The summary's right-way minimum is the CSV's (4 significant digits), with the article's value.
  v=$(printf '%.4g' "$(cut -d, -f3 <<<"$right")"); a=$(printf '%.2f' "$(cut -d, -f1 <<<"$right")")
  article=$([ $beta = 5 ] && echo 0.3 || echo 0.55)
  grep -q "^  beta = $beta deg: right-way minimum $v at alpha $a (article: about $article for its geometry)$" <<<"$out" \
    || fail "beta $beta: summary line for $v at $a: $out"
  v=$(printf '%.4g' "$(cut -d, -f3 <<<"$wrong")")
  grep -q "^    wrong-way minimum $v at alpha .* (discarded, not a solution)$" <<<"$out" || fail "beta $beta: wrong-way line"
  # The rows flagged wrong way are a band around the wrong-way minimum, away from the right one.
  [ "$(awk -F, -v b=$beta '$2==b && $4==1' "$sw" | wc -l)" -gt 100 ] || fail "beta $beta: wrong-way band"
done

out=$("$vrcm" landscape --scenario skewed --heuristic distance --csv "$tmp/d.csv" --png "$tmp/d.png" --sweep-png "$tmp/s.png") || fail "distance exited $?"
head -1 "$tmp/d.csv" | grep -q "^alpha_deg,beta_deg,d_normal_mm,wrong_way,d_mm$" || fail "distance CSV header"
[ -s "$tmp/d.png" ] && [ -s "$tmp/s.png" ] || fail "distance PNGs"
echo "landscape_cli: ok"
