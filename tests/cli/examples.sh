#!/bin/sh
# SPDX-License-Identifier: MIT
# The method end to end: the two tutorial examples and the bands appendix
# (examples/*/run.sh, QUICK=1: fewer rays), checked for physical sense, and
# the energy balance of a window against a hand computation.
#
# 1. Energy: under a sky of uniform radiance L = 1 over a ground of
#    reflectance 0.2 (the modelled ground plane), the outside of a vertical
#    window receives E = pi L (1 + 0.2) / 2 (half of every ring about the
#    horizontal normal is sky, half ground, radiance 0.2 L); through a pane of
#    hemispherical transmittance tau_dif the transmitted irradiance is
#    tau_dif E, uniform over the opening, and the flux 3 m^2 times that.
#    Sensors 1 cm inside the glass facing out see the opening over 99.98 % of
#    their hemisphere, so V.T.D.S there must give tau_dif E.  tau_dif is
#    integrated here in awk from the pane's equations (Fresnel at n = 1.52,
#    absorption chosen for Tvis 0.7; and a pane without reflection, n = 1,
#    Tvis 0.95), independently of lumx's Klems T.
#    Tolerance 0.5 %: the Monte Carlo noise of D (256 samples a bin) and V
#    is 0.1 % (1 sigma) a value, the missed view 0.02 %: over 30 seeds the
#    values lay 0.05 % low on average, 0.28 % off at worst (120 values).
# 2. Example 1 (one south window, three fenestrations): workplane
#    illuminance falls with distance from the window for every fenestration,
#    at Dec 21 15:00 and in the annual mean; the rooftop gets more than any
#    workplane sensor; the shades transmit less than the clear pane.  With
#    ../shared/reference/room1 (the same room, traced by Radiance), the blind
#    on Dec 21 15:00 against the product of Radiance's matrices with its
#    high-quality V (photocells_uhq.vmx, blinds30.xml, window_mf4_nr.dmx,
#    dec21_15h_mf4.vec: 1998 / 1028 / 371 / 242 / 173 lux), within 9 %.
#    ASE from the example's own C_ds.S_sun: more direct-sun hours at 1 m than
#    at 5 m, and the same ASE for the three fenestrations (bare glazing).  The
#    README's 1962 / 1016 / 371 / 219 / 175 come from photocells.vmx, whose
#    noise puts sensor 4 9 % low: against them our result was 11 % high on
#    average over 40 seeds.  Our D with 4096 samples a bin and V with 16384
#    carry 0.7-1.3 % (1 sigma, 30 seeds); Radiance's D (-c 1000, about one
#    ray a bin into each sun patch) sits 1-3.4 % below ours on every sensor,
#    a fixed offset of that file; 9 % is the largest offset plus 4 sigma.
# 3. Example 2 (two south windows and an east one): the east window
#    dominates at 07:00, the south pair at 13:00 (compared with the same
#    clear glazing on both).
# 4. Bands: the scheduled shade lies between all-clear and all-shaded.
set -u
: "${LUMX:?}" "${SRCDIR:?}"
E=$SRCDIR/examples
work=$(mktemp -d "${TMPDIR:-/tmp}/lumx-ex.XXXXXX")
trap 'rm -rf "$work"' EXIT
cd "$work"
fails=0 n=0 skips=0
ok() { n=$((n + 1)); echo "ok $n - $1"; }
bad() { n=$((n + 1)); fails=$((fails + 1)); echo "FAIL $n - $1"; }
skip() { n=$((n + 1)); skips=$((skips + 1)); echo "SKIP $n - $1"; echo "SKIPPED: $1" >&2; }
check() { # NAME AWK-CONDITION-PROGRAM FILE...: the program exits 0 when it holds
    name=$1 prog=$2
    shift 2
    if awk "$prog" "$@"; then ok "$name"; else bad "$name"; fi
}
# the values of an ascii Radiance matrix (after its header), first component
vals() { sed '1,/^[[:space:]]*$/d' "$1" | awk 'NF { printf "%.6g\n", $1 }'; }

# ---- 1. energy balance of the window ---------------------------------------------------
R=$E/room
mkdir energy && cd energy
printf '1.0 0.01 1.5 0 -1 0\n2.0 0.01 1.5 0 -1 0\n3.0 0.01 1.5 0 -1 0\n2.0 0.01 1.2 0 -1 0\n' > win.pts
"$LUMX" trace -q --daylight --window window --mf 4 --samples 256 -o D.lmx "$R/outside.rad" \
    "$R/window.rad" &&
    "$LUMX" trace -q --sensors win.pts --window window --samples 4096 -o V.lmx "$R/room.mat" \
        "$R/room.rad" "$R/window.rad" &&
    "$LUMX" gen --shape 2306x1 --range 1:1 --rows "sky mf=4 ground=first" --units radiance \
        sky.lmx || bad "energy: the matrices"
tdif() { # TVIS N: the pane's hemispherical transmittance, 2 int tau(t) cos t sin t dt
    awk -v tv="$1" -v n="$2" 'BEGIN { r0 = ((n - 1) / (n + 1))^2; A = tv * r0 * r0; B = (1 - r0)^2
        a0 = r0 > 0 ? 2 * tv / (B + sqrt(B * B + 4 * A * tv)) : tv
        pi = atan2(0, -1); N = 20000; s = 0
        for (i = 0; i < N; i++) {
            t = (i + 0.5) * pi / 2 / N; c = cos(t); st = sin(t) / n; ct = sqrt(1 - st * st)
            rs = ((c - n * ct) / (c + n * ct))^2; rp = ((n * c - ct) / (n * c + ct))^2
            a = a0^(1 / ct)
            T = (1 - rs)^2 * a / (1 - rs * rs * a * a) + (1 - rp)^2 * a / (1 - rp * rp * a * a)
            s += T / 2 * cos(t) * sin(t) * pi / 2 / N }
        printf "%.8f", 2 * s }'
}
for pane in "0.7 1.52" "0.95 1"; do
    set -- $pane
    "$LUMX" bsdf --glazing "$1" --index "$2" T.lmx &&
        "$LUMX" timestep V.lmx T.lmx D.lmx sky.lmx --to ascii -o e.txt || { bad "energy: $pane"; continue; }
    want=$(awk -v t="$(tdif "$1" "$2")" 'BEGIN { printf "%.6f", atan2(0, -1) * 1.2 / 2 * t }')
    vals e.txt > e.v
    check "energy: pane Tvis $1, n $2: transmitted irradiance $(tr '\n' ' ' < e.v)= $want (flux $(awk -v w="$want" 'BEGIN { printf "%.4f", 3 * w }') W per unit sky radiance) within 0.5 %" \
        "{ d = \$1 / $want - 1; if (d < -0.005 || d > 0.005) bad = 1 } END { exit bad || NR != 4 }" e.v
done
cd ..

# ---- 2. example 1: one south window, three fenestrations --------------------------------
if DSAMPLES=4096 VSAMPLES=16384 QUICK=1 RES=48x36 SAMPLES=16 sh "$E/one-window/run.sh" "$LUMX" one > one.log 2>&1; then
    ok "example 1 runs"
    cd one
    for F in clear blinds fabric; do
        vals dec21_$F.txt > d_$F.v
        check "example 1, $F: Dec 21 15:00 falls with distance ($(tr '\n' ' ' < d_$F.v | cut -c1-60))" \
            'NR > 1 && !($1 < prev) { bad = 1 } { prev = $1 } END { exit bad || NR != 5 }' d_$F.v
        "$LUMX" mean --over cols year_$F.lmx --to ascii -o m_$F.txt
        vals m_$F.txt > m_$F.v
        check "example 1, $F: annual mean falls with distance ($(tr '\n' ' ' < m_$F.v | cut -c1-60))" \
            'NR > 1 && !($1 < prev) { bad = 1 } { prev = $1 } END { exit bad || NR != 5 }' m_$F.v
    done
    vals dec21_roof.txt > roof.v
    check "example 1: the rooftop ($(cat roof.v)) above every workplane sensor" \
        'NR == FNR { r = $1; next } $1 >= r { bad = 1 } END { exit bad || !(r > 0) || NR != 6 }' roof.v d_clear.v
    # the first file is the clear pane's five values, each next file five of a shade's
    below='FNR == NR { c[FNR] = $1; next } FNR == 1 { nf++ } !($1 < c[FNR]) { bad = 1 } FNR > 5 { bad = 1 }
        END { exit bad || NR != 5 * (nf + 1) || nf != 2 }'
    check "example 1: blind and fabric below clear, sensor by sensor, Dec 21 15:00" "$below" \
        d_clear.v d_blinds.v d_fabric.v
    check "example 1: blind and fabric below clear, sensor by sensor, annual mean" "$below" \
        m_clear.v m_blinds.v m_fabric.v
    if [ -d "${SHARED:-}/reference/room1" ] && [ -f "$SHARED/data/frads/blinds30.xml" ]; then
        check "example 1 against Radiance (room1): blind, Dec 21 15:00, $(tr '\n' ' ' < d_blinds.v | cut -c1-50) vs 1998 1028 371 242 173 within 9 %" \
            'BEGIN { split("1998.2 1028.5 370.8 241.6 173.4", w) } { d = $1 / w[NR] - 1; if (d < -0.09 || d > 0.09) bad = 1 } END { exit bad || NR != 5 }' d_blinds.v
    else
        skip "example 1 against Radiance (room1): ../shared/ is not present (expected at ${SHARED:-?})"
    fi
    # ASE from lumx alone (C_ds.S_sun through the bare pane, the same for every
    # fenestration): computed, and the sensor 1 m from the window gets more
    # hours of direct sun >= 1000 lux than the one at 5 m (the opening,
    # z 1-2 m, seen from 0.8 m high: the sun must stand 11-50 deg high at 1 m,
    # 2-14 deg at 5 m); deterministic (no noise in C_ds)
    awk '!/^#/ { print $12 }' metrics_clear.txt > ase.v
    check "example 1: ASE hours fall from 1 m to 5 m ($(tr '\n' ' ' < ase.v))" \
        'NR == 1 { a = $1 } { b = $1 } END { exit !(NR == 5 && a > b && a > 250) }' ase.v
    check "example 1: ASE reported for every fenestration, the same (bare glazing)" \
        'FNR == 1 { nf++ } /^# grid:/ { if (!match($0, /ASE1000,250 [0-9.]+ %/)) bad = 1; a[nf] = substr($0, RSTART, RLENGTH) }
         END { exit bad || nf != 3 || a[1] != a[2] || a[2] != a[3] }' metrics_clear.txt metrics_blinds.txt metrics_fabric.txt
    # five-phase against three-phase (clear pane): the grid's year of light
    # within 5 % (the same sun, redistributed between the sensors -- by up to
    # 5 % a sensor in a clear year -- and seen through the pane's angular
    # transmittance instead of a Klems T; measured +0.2 % with Oakland's
    # weather, +1.8 % in lumx's clear year); the smeared direct sun
    # (V_d.T.D_d.S_d) gives at least the hours >= 1000 lux that the sun at
    # sun resolution gives, and some at 3 m, where the opening lets no sun
    # >= 1000 lux reach (Oakland: 1119 408 42 0 0 against 902 238 0 0 0)
    vals sum3.txt > s3.v
    vals sum5.txt > s5.v
    check "example 1: five-phase annual light of the grid within 5 % of three-phase (by sensor $(paste s3.v s5.v | awk '{ printf "%+.1f%% ", 100 * ($2 / $1 - 1) }'))" \
        'NR == FNR { a += $1; next } { b += $1 } END { d = b / a - 1; exit !(d > -0.05 && d < 0.05) || FNR != 5 }' s3.v s5.v
    awk '!/^#/ { print $12 }' metrics5_clear.txt > h5.v
    awk '!/^#/ { print $12 }' metrics_smeared.txt > hs.v
    check "example 1: smeared direct sun ($(tr '\n' ' ' < hs.v)) >= at sun resolution ($(tr '\n' ' ' < h5.v)), and some at 3 m where there is none" \
        'NR == FNR { e[FNR] = $1; next } $1 < e[FNR] { bad = 1 } FNR == 3 { far = $1 > 0 && e[3] == 0 } END { exit bad || !far || FNR != 5 }' h5.v hs.v
    # the frames are named by their time step in the year (Jan 21 12:30 is step 492, Dec 21 12:30 step 8508)
    for f in moment_clear.hdr moment_clear.png sheet_clear.png seq_clear_0492.hdr seq_clear_8508.hdr; do
        [ -s "$f" ] || bad "example 1: $f missing"
    done
    cd ..
else
    bad "example 1 runs"
    tail -20 one.log
fi

# ---- 3. example 2: two window groups -------------------------------------------------------
if QUICK=1 sh "$E/two-facades/run.sh" "$LUMX" two > two.log 2>&1; then
    ok "example 2 runs"
    cd two
    e7=$(cat lux_east_0700.total) c7=$(cat lux_southclear_0700.total)
    e13=$(cat lux_east_1300.total) c13=$(cat lux_southclear_1300.total)
    check "example 2: at 07:00 the east window ($e7 lux summed over the sensors) dominates the south pair with the same glazing ($c7)" \
        "BEGIN { exit !($e7 > 2 * $c7) }"
    check "example 2: at 13:00 the south pair ($c13, clear) dominates the east window ($e13)" \
        "BEGIN { exit !($c13 > $e13) }"
    cd ..
else
    bad "example 2 runs"
    tail -20 two.log
fi

# ---- 4. bands under an overhang, scheduled shade ---------------------------------------------
if QUICK=1 sh "$E/bands/run.sh" "$LUMX" bands > bands.log 2>&1; then
    ok "bands example runs"
    cd bands
    for y in clear scheduled shade; do
        awk '!/^#/ { print $11 }' metrics_$y.txt > $y.v
    done
    check "bands: scheduled between all-shaded and all-clear at every sensor ($(tr '\n' ' ' < scheduled.v))" \
        'FILENAME ~ /clear/ { c[FNR] = $1; next } FILENAME ~ /^shade/ { s[FNR] = $1; next }
         !($1 <= c[FNR] && $1 >= s[FNR] && s[FNR] < c[FNR]) { bad = 1 } END { exit bad || NR != 15 || FNR != 5 }' \
        clear.v shade.v scheduled.v
    cd ..
else
    bad "bands example runs"
    tail -20 bands.log
fi

echo "$n checks, $fails failed, $skips skipped"
[ "$fails" = 0 ]
