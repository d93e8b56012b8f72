#!/bin/sh
# The vendor-model Duffing pair and n = 10 chain (TI TL082 + ADI AD633 macromodels): periodic
# steady state and frequency response over ω·RC ∈ [0.8, 2.4] (81 points, up and down sweeps in
# parallel, 200 fixed steps per period), and the pair against the ideal equations.
# Run from the repository root after `cargo build --release`, with the vendors' files in
# $RESONA_VENDOR_MODELS (default ../shared/vendor-models).
#   CHAIN=0 examples/vendor_figures.sh     # the pair only (minutes; the chain takes one to two hours)
# Output: CSVs, logs and `/usr/bin/time -v` reports in ${OUT:-out/vendor}, plots in docs/img/.
# An interrupted chain run continues where it stopped when the script is run again (--resume).
set -e
R=${R:-target/release/resona}
OUT=${OUT:-out/vendor}
CHAIN=${CHAIN:-1}
RESONA_VENDOR_MODELS=${RESONA_VENDOR_MODELS:-../shared/vendor-models}
export RESONA_VENDOR_MODELS
STEPS=200
RC=9.64e-4 # R·C = 10 kΩ · 96.4 nF, s
# ω·RC = 0.8 … 2.4 in rad/s
W=$(awk -v rc=$RC 'BEGIN { printf "%.17g:%.17g:81", 0.8 / rc, 2.4 / rc }')
TIME="/usr/bin/time -v"
command -v /usr/bin/time >/dev/null || TIME=
mkdir -p "$OUT" docs/img

# A(v(vi))/f → Qi, one CSV per run, columns sweep,omega(ω·RC),Q1…
to_q() {
  awk -F, -v rc=$RC -v f=0.1 -v n="$3" 'NR == 1 {
      printf "sweep,omega"; for (i = 1; i <= n; i++) printf ",Q%d", i; print ""; next }
    { printf "%s,%.6g", $1, $2 * rc; for (i = 1; i <= n; i++) printf ",%.10g", $(3 + i) / f; print "" }' \
    "$1" >"$2"
}

# The pair: frequency response (plot in V against rad/s) …
$TIME -o "$OUT/pair_fresp.time" $R fresp netlists/duffing_pair_vendor.cir --source VDRV \
  --omega "$W" --probe 'v(v1),v(v2)' --steps $STEPS -o "$OUT/pair_fresp.csv" \
  --plot docs/img/vendor_pair_fresp.png 2>"$OUT/pair_fresp.log"
# … against the ideal equations (Eq. 12, paper parameters) on the same ω·RC grid …
$TIME -o "$OUT/pair_compare.time" $R compare netlists/duffing_pair_vendor.cir --source VDRV \
  --omega 0.8:2.4:81 --probe 'v(v1),v(v2)' --n 2 --d 0.1 --w0sq 1 --beta 1 --delta 1 --f 0.1 \
  --direction both --steps $STEPS -o "$OUT/pair_compare.csv" \
  --plot docs/img/vendor_pair_compare.png 2>"$OUT/pair_compare.log"
# … and against the equations with ω0² raised by the multipliers' offsets (see docs/vendor.md).
$R duffing --n 2 --d 0.1 --w0sq 1.048 --beta 1 --delta 1 --f 0.1 --omega 0.8:2.4:81 \
  --direction up -o "$OUT/ode_w0sq_1.048.csv" 2>"$OUT/ode_w0sq_1.048.txt"
awk -F, 'NR == 1 { print "sweep,omega,Q1,Q2"; next } $1 == "up" { print $1 "," $2 "," $3 "," $6 }' \
  "$OUT/pair_compare.csv" >"$OUT/pair_circuit_q.csv"
$R plot "$OUT/ode_w0sq_1.048.csv" "$OUT/pair_circuit_q.csv" --y Q1 Q2 --width 1000 --height 500 \
  -o docs/img/vendor_pair_offset.png \
  --title 'Vendor pair (markers) and the equations with w0^2 = 1.048 (line), up sweep'

if [ "$CHAIN" = 1 ]; then
  # The n = 10 chain with the paper's Section 3 parameters (d = 0.05), every cell probed.
  $R gen chain --n 10 --d 0.05 --w0sq 1 --beta 1 --delta 1 --f 0.1 --model vendor --periods 0 \
    -o "$OUT/chain10_vendor.cir"
  probes=$(seq -s, -f 'v(v%g)' 1 10)
  $TIME -o "$OUT/chain10_fresp.time" $R fresp "$OUT/chain10_vendor.cir" --source VDRV \
    --omega "$W" --probe "$probes" --steps $STEPS -o "$OUT/chain10_fresp.csv" --resume \
    2>"$OUT/chain10_fresp.log"
  to_q "$OUT/chain10_fresp.csv" "$OUT/chain10_q.csv" 10
  $R duffing --n 10 --d 0.05 --w0sq 1 --beta 1 --delta 1 --f 0.1 --omega 0.8:2.4:321 \
    --direction both -o "$OUT/ode_n10.csv" 2>"$OUT/ode_n10.txt"
  $R plot "$OUT/ode_n10.csv" "$OUT/chain10_q.csv" --y Q1 --width 1000 --height 500 \
    -o docs/img/vendor_chain10_q1.png \
    --title 'n = 10 vendor chain: Q1, circuit (markers) and ideal equations (line)'
fi
