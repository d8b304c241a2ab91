#!/usr/bin/env bash
# vrcm scenario list|show|export: the built-ins are listed and shown, export writes a file
# that reads back identically, and bad input exits 2 with one message naming the field and
# leaves no file behind.
. "$(dirname "$0")/lib.bash"

out=$("$vrcm" scenario list) || fail "list exited $?"
for n in default skewed table1-set1 table1-set2 table1-set3; do
  grep -q "^$n " <<<"$out" || fail "list lacks $n: $out"
done
grep -q "table1-set3 .*initial angle  51.4 deg, target displacement  118.2 mm" <<<"$out" || fail "set 3 figures: $out"

out=$("$vrcm" scenario show table1-set1) || fail "show exited $?"
grep -q "Scenario table1-set1" <<<"$out" || fail "show has no title"
grep -q "angle deviation 15.60 deg, target displacement 21.20 mm" <<<"$out" || fail "show lacks initial figures: $out"
grep -q "preset fob-2004; position RMS 2.54 mm" <<<"$out" || fail "show lacks the tracker"

# export to stdout and to a file; the file reads back to the same export
"$vrcm" scenario export skewed > "$tmp/a.json" || fail "export exited $?"
"$vrcm" scenario export skewed --output "$tmp/b.json" || fail "export --output exited $?"
cmp -s "$tmp/a.json" "$tmp/b.json" || fail "stdout and --output differ"
"$vrcm" scenario export "$tmp/b.json" > "$tmp/c.json" || fail "re-export of the file exited $?"
cmp -s "$tmp/a.json" "$tmp/c.json" || fail "export does not read back identically"
grep -q '"dropout_probability": 0' "$tmp/a.json" || fail "export lacks defaulted fields"
"$vrcm" scenario show "$tmp/b.json" | grep -q "Scenario skewed" || fail "show FILE"

sed 's/"axes": \[\[[^]]*\], \[[^]]*\], \[[^]]*\]\]/"axes": [[1, 0, 0], [0, 1, 0], [1, 1, 0]]/' "$tmp/a.json" > "$tmp/coplanar.json"
grep -q '\[1, 1, 0\]' "$tmp/coplanar.json" || fail "test setup: sed did not replace the axes"
expect_bad "robot.stage.axes[2]: axes are coplanar" scenario show "$tmp/coplanar.json"
sed 's/"rate_hz"/"rate_Hz"/' "$tmp/a.json" > "$tmp/typo.json"
expect_bad "tracker.rate_Hz: unknown key" scenario export "$tmp/typo.json" --output "$tmp/out.json"
[ ! -e "$tmp/out.json" ] || fail "a refused export left a file"
echo '{"name": "x", "plan": {"entry_mm": [0, 0, 0], "target_mm": [0, 0, 0]}}' > "$tmp/same.json"
expect_bad "plan.target_mm: target equals the entry point" scenario show "$tmp/same.json"
echo '{"name": "x", "plan": ' > "$tmp/broken.json"
expect_bad "malformed JSON" scenario show "$tmp/broken.json"
expect_bad "no built-in scenario of that name" scenario show no-such-scenario
expect_bad "unknown option '--bogus'" scenario show default --bogus
expect_bad "unknown subcommand 'frobnicate'" scenario frobnicate
expect_bad "--output: cannot write" scenario export default --output "$tmp/no/such/dir/x.json"
ls "$tmp/no" >/dev/null 2>&1 && fail "a refused export created a directory"
echo "scenario_cli: ok"
