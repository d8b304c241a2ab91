#!/usr/bin/env bash
# vrcm report LOG -o DIR: one self-contained HTML page (images as data URIs, no script, nothing
# fetched) and the PNGs it embeds; then checked as a person would: rendered in headless
# Chromium (when installed) and the screenshot must show the plots (coloured plot lines, not a
# blank or text-only page). Bad input: exit 2, one message, no folder.
. "$(dirname "$0")/lib.bash"
command -v python3 >/dev/null || fail "python3 is needed to check the page"

"$vrcm" run --scenario table1-set2 --seed 3 --record "$tmp/a.jsonl" >/dev/null || fail "record"
out=$("$vrcm" report "$tmp/a.jsonl" -o "$tmp/rep"); rc=$?
[ $rc -eq 0 ] || fail "report exited $rc: $out"
[ -f "$tmp/rep/report.html" ] || fail "no report.html"
python3 - "$tmp/rep" <<'PY' || fail "report content"
import os, re, sys
d = sys.argv[1]
html = open(os.path.join(d, "report.html")).read()
imgs = re.findall(r'<img [^>]*src="data:image/png;base64,', html)
pngs = [f for f in os.listdir(d) if f.endswith(".png")]
assert len(imgs) >= 5 and len(imgs) == len(pngs), (len(imgs), pngs)
for f in pngs:
    assert open(os.path.join(d, f), "rb").read(8) == b"\x89PNG\r\n\x1a\n", f
assert "<script" not in html.lower() and "http://" not in html and "https://" not in html
for words in ("Status:", "Final errors", "Plan", "Calibrations", "Convergence", "Alpha-beta path", "Excursion", "Timings"):
    assert words in html, words
PY

# Bad input: a log that is not one; no folder is made.
echo '{"name": "x"}' >"$tmp/bad.jsonl"
out=$("$vrcm" report "$tmp/bad.jsonl" -o "$tmp/none" 2>"$tmp/err"); rc=$?
[ $rc -eq 2 ] || fail "bad log exited $rc"
[ -z "$out" ] || fail "bad log wrote to stdout"
[ -e "$tmp/none" ] && fail "bad log left a folder"

browser=$(command -v chromium || command -v chromium-browser || true)
if [ -z "$browser" ]; then
  echo "ok (no chromium: page not rendered)"
  exit 0
fi
# HOME and the profile in the temporary folder: nothing of the user's is touched.
HOME="$tmp" timeout 120 "$browser" --headless --no-sandbox --disable-gpu --hide-scrollbars \
  --user-data-dir="$tmp/profile" --window-size=1000,2600 --screenshot="$tmp/shot.png" \
  "file://$tmp/rep/report.html" >/dev/null 2>&1 || fail "chromium could not render the page"
[ -f "$tmp/shot.png" ] || fail "no screenshot"
python3 - "$tmp/shot.png" <<'PY' || fail "the screenshot does not show the plots"
# A minimal PNG reader (8-bit RGB/RGBA, non-interlaced, as Chromium writes): count the pixels of
# the plots' line colours (saturated blue and orange), which text and tables never have.
import struct, sys, zlib
data = open(sys.argv[1], "rb").read()
assert data[:8] == b"\x89PNG\r\n\x1a\n"
pos, idat = 8, b""
while pos < len(data):
    n, kind = struct.unpack(">I4s", data[pos:pos + 8])
    body = data[pos + 8:pos + 8 + n]
    if kind == b"IHDR":
        w, h, depth, ctype, _, _, interlace = struct.unpack(">IIBBBBB", body)
    elif kind == b"IDAT":
        idat += body
    pos += 12 + n
assert depth == 8 and ctype in (2, 6) and interlace == 0, (depth, ctype, interlace)
bpp = 3 if ctype == 2 else 4
raw, stride = zlib.decompress(idat), w * bpp
prev, rows, i = bytearray(stride), [], 0
for _ in range(h):
    f, line = raw[i], bytearray(raw[i + 1:i + 1 + stride])
    i += 1 + stride
    for x in range(stride):
        a = line[x - bpp] if x >= bpp else 0
        b = prev[x]
        c = prev[x - bpp] if x >= bpp else 0
        if f == 1: line[x] = (line[x] + a) & 255
        elif f == 2: line[x] = (line[x] + b) & 255
        elif f == 3: line[x] = (line[x] + (a + b) // 2) & 255
        elif f == 4:
            p = a + b - c
            pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
            line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
    rows.append(line)
    prev = line
blue = orange = 0
for line in rows:
    for x in range(0, stride, bpp * 2):
        r, g, b = line[x], line[x + 1], line[x + 2]
        if b > 150 and r < 80 and b - g > 40: blue += 1
        elif r > 200 and 90 < g < 180 and b < 80: orange += 1
print("plot pixels: blue", blue, "orange", orange)
assert blue > 500 and orange > 200, (blue, orange)
PY
echo ok
