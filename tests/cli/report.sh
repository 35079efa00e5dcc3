#!/bin/sh
# SPDX-License-Identifier: MIT
# lumx metrics --report DIR: the one-page summary.  Without a browser: the
# files are there, whole, and the page names them and holds the table, one row
# per sensor.  In Debian's headless chromium (a loud SKIP, exit 77, when it is
# not installed): the page loads every picture (each img complete with a
# natural width), shows the table's rows, and nothing overflows the window
# (the page's scroll width within an 800-pixel window, narrower than the heat
# map); and a screenshot of it shows the pictures: the colours of the heat
# map's and the plan's bands are on the screen where only text and white would
# be without them.
set -u
: "${LUMX:?}"
work=$(mktemp -d "${TMPDIR:-/tmp}/lumx-report.XXXXXX")
trap 'rm -rf "$work"' EXIT
cd "$work"
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }

# six sensors 1 m apart, their positions from lumx trace; a clear year
K='klems basis=full normal=0,1,0 up=0,0,1'
printf 'void plastic w 0 0 5 .5 .5 .5 0 0\nw polygon floor 0 0 12 0 0 0 4 0 0 4 3 0 0 3 0\nvoid glow window 0 0 4 1 1 1 0\nwindow polygon pane 0 0 12 1 0 2 3 0 2 3 0 1 1 0 1\n' > r.rad
printf '1 1 0.8 0 0 1\n2 1 0.8 0 0 1\n3 1 0.8 0 0 1\n1 2 0.8 0 0 1\n2 2 0.8 0 0 1\n3 2 0.8 0 0 1\n' > g.pts
"$LUMX" trace -q --sensors g.pts --window window --samples 4 -o v.lmx r.rad &&
    "$LUMX" weather --clear w.wea && "$LUMX" sky -q -m 1 w.wea s.lmx &&
    "$LUMX" gen --shape 145x145 --seed 2 --range 0:0.01 --rows "$K" --cols "$K" t.lmx &&
    "$LUMX" gen --shape 145x146 --seed 3 --range 0:0.05 --rows "$K" --cols "sky mf=1 ground=first" d.lmx &&
    "$LUMX" timestep v.lmx t.lmx d.lmx s.lmx | "$LUMX" lux - -o e.lmx &&
    "$LUMX" gen --shape 672x1 --rows 'pixel width=32 height=21' --units luminance m.lmx &&
    "$LUMX" image convert --falsecolor m.lmx moment.png ||
    { echo "FAIL: the inputs"; exit 1; }

"$LUMX" metrics --report rep --report-picture moment.png e.lmx > table.txt ||
    fail "metrics --report exits 0"
for f in index.html plan.svg heatmap.svg moment.png; do
    [ -s "rep/$f" ] || fail "rep/$f written"
done
cmp -s moment.png rep/moment.png || fail "the picture copied as it is"
for id in summary metrics plan heatmap picture; do
    grep -q "id=\"$id\"" rep/index.html || fail "the page has #$id"
done
rows=$(sed -n '/<tbody>/,/<\/tbody>/p' rep/index.html | grep -c '^<tr>')
[ "$rows" = 6 ] || fail "the table has 6 sensor rows (has $rows)"
grep -q '</html>' rep/index.html || fail "the page is whole"
# the grid's line of the table in the summary, ASE included: without the
# direct sun it says why it is missing; with it, a value and an hours column
grep -q 'ASE not computed (needs --direct or --suns)</p>' rep/index.html ||
    fail "the summary says ASE was not computed"
"$LUMX" metrics --report rep3 --direct e.lmx e.lmx > table3.txt || fail "metrics --report --direct"
g=$(sed -n 's/^# grid: //p' table3.txt)
grep -q "; $g</p>" rep3/index.html || fail "the summary ends in the table's grid line: $g"
case $g in *"ASE1000,250 "*" % of the area") ;; *) fail "the grid line has ASE: $g" ;; esac
[ "$(grep -c '<th>ASE h</th>' rep3/index.html)" = 1 ] || fail "an ASE hours column"
[ "$(grep -c '<th>ASE h</th>' rep/index.html)" = 0 ] || fail "no ASE column without it"
# bad input: a picture that does not exist, and --report-picture alone
"$LUMX" metrics --report rep2 --report-picture none.png e.lmx > /dev/null 2>err.txt &&
    fail "a missing picture is an error"
grep -q 'none.png' err.txt || fail "the error names the missing picture"
[ ! -e rep2/index.html ] || fail "no page after an error"
"$LUMX" metrics --report-picture moment.png e.lmx > /dev/null 2>&1
[ $? = 2 ] || fail "--report-picture without --report is a usage error"

if [ "$fails" != 0 ]; then
    echo "$fails check(s) failed"
    exit 1
fi

browser=
for b in chromium chromium-browser google-chrome; do
    command -v "$b" > /dev/null 2>&1 && { browser=$b; break; }
done
if [ -z "$browser" ]; then
    echo "SKIP: no headless browser (apt-get install chromium): the page was not loaded" >&2
    echo "SKIP: no headless browser (apt-get install chromium)"
    exit 77
fi
command -v python3 > /dev/null 2>&1 || { echo "SKIP: no python3 to read the screenshot" >&2; exit 77; }
run_browser() { # ARGS...: headless, no sandbox (root in CI), its own profile
    timeout 120 "$browser" --headless --no-sandbox --disable-gpu --disable-dev-shm-usage \
        --no-first-run \
        --user-data-dir="$work/profile" --allow-file-access-from-files \
        --hide-scrollbars --window-size=800,2400 "$@" 2>> browser.log
}

# a browser that is installed but cannot start here (no /dev/shm, a locked
# down container) is a missing facility, not a fault of the page
printf '<html><head><title>ALIVE</title></head><body></body></html>\n' > alive.html
run_browser --dump-dom "file://$work/alive.html" > alive.dom
if ! grep -q '<title>ALIVE</title>' alive.dom; then
    echo "SKIP: $browser does not run here: $(tail -3 browser.log | tr '\n' ' ')" >&2
    echo "SKIP: $browser does not run here"
    exit 77
fi

# the same page with a check appended: its verdict goes into the title
sed 's|</body>|<script>\
window.addEventListener("load", function () {\
  var imgs = document.images, bad = [];\
  for (var i = 0; i < imgs.length; i++)\
    if (!imgs[i].complete \|\| !(imgs[i].naturalWidth > 0)) bad.push(imgs[i].id);\
  var over = document.documentElement.scrollWidth > window.innerWidth;\
  var rows = document.querySelectorAll("#metrics tbody tr").length;\
  document.title = "CHECK imgs=" + imgs.length + " bad=" + bad.join(",") + " overflow=" + over + " rows=" + rows;\
});\
</script></body>|' rep/index.html > rep/check.html
run_browser --virtual-time-budget=10000 --dump-dom "file://$work/rep/check.html" > dom.html
verdict=$(sed -n 's|.*<title>\(CHECK[^<]*\)</title>.*|\1|p' dom.html)
echo "browser: $verdict"
[ "$verdict" = "CHECK imgs=3 bad= overflow=false rows=6" ] ||
    fail "in $browser: 3 pictures loaded, no overflow, 6 rows (got \"$verdict\"; $(tail -3 browser.log))"

run_browser --screenshot="$work/shot.png" "file://$work/rep/index.html" > /dev/null
[ -s shot.png ] || fail "a screenshot ($(tail -3 browser.log))"
# the screenshot: 8-bit PNG read with zlib.  Coloured pixels (not grey):
# the heat map's bottom band alone (its nights: a third of 730 x 240 pixels,
# 58000, as the page shows it at its width) is more than 20000; the plan's
# cells (6 of some 90 x 90) and the moment's picture (480 x 278) add more
# than 20000 besides; the page is mostly white.
if [ -s shot.png ]; then
    python3 - shot.png << 'EOF' || fail "the screenshot shows the pictures"
import struct, sys, zlib
d = open(sys.argv[1], 'rb').read()
assert d[:8] == b'\x89PNG\r\n\x1a\n'
p, idat = 8, b''
while p < len(d):
    n, t = struct.unpack('>I4s', d[p:p + 8])
    if t == b'IHDR':
        w, h, depth, ctype = struct.unpack('>IIBB', d[p + 8:p + 18])
    elif t == b'IDAT':
        idat += d[p + 8:p + 8 + n]
    p += 12 + n
assert depth == 8 and ctype in (2, 6), (depth, ctype)
bpp = 3 if ctype == 2 else 4
raw, stride = zlib.decompress(idat), w * bpp
rows, prev, o = [], bytearray(stride), 0
for y in range(h):
    f, line = raw[o], bytearray(raw[o + 1:o + 1 + stride])
    o += 1 + stride
    for i in range(stride):
        a = line[i - bpp] if i >= bpp else 0
        b = prev[i]
        c = prev[i - bpp] if i >= bpp else 0
        if f == 1: line[i] = (line[i] + a) & 255
        elif f == 2: line[i] = (line[i] + b) & 255
        elif f == 3: line[i] = (line[i] + (a + b) // 2) & 255
        elif f == 4:
            pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2 * c)
            line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
    rows.append(line)
    prev = line
dark = colour = white = 0
for line in rows:
    for x in range(0, stride, bpp):
        r, g, b = line[x], line[x + 1], line[x + 2]
        if r == g == b == 255:
            white += 1
        elif max(r, g, b) - min(r, g, b) > 100:
            colour += 1
            # the bottom band of any scale: dark blue (image_plot.c's palette)
            if b > 120 and r < 40 and g < 60:
                dark += 1
print("screenshot %dx%d: %d coloured, %d of them the bottom band, %d white" % (w, h, colour, dark, white))
assert w == 800, w
# the nights of the heat map, a third of its 730 x 240 cells at the page's scale
assert dark > 20000, dark
# the plan's cells and the moment's picture besides
assert colour > dark + 20000, (colour, dark)
assert white > w * h // 4, white
EOF
fi
if [ "$fails" != 0 ]; then
    echo "$fails check(s) failed"
    exit 1
fi
echo "all report checks passed"
