#!/bin/sh
# Reproduces the numbers and plots of docs/paper.md. Run from the repository root after
# `cargo build --release`. Output goes to ${OUT:-out/paper} and docs/img/.
set -e
R=target/release/resona
OUT=${OUT:-out/paper}
mkdir -p "$OUT" docs/img
# Fig. 1: n = 2, d = 0.1, beta = 1 — HB theory, ODE, circuit.
$R hb --d 0.1 --w0sq 1 --beta 1 --delta 1 --f 0.1 --omega 0.8:2.4:161 -o "$OUT/fig1_hb.csv"
$R duffing --n 2 --d 0.1 --w0sq 1 --beta 1 --delta 1 --f 0.1 --omega 0.8:2.4:161 -o "$OUT/fig1_ode.csv" 2>"$OUT/fig1_ode.txt"
$R compare netlists/duffing_pair.cir --source VDRV --omega 0.8:2.4:65 --probe 'v(v1),v(v2)' \
  --n 2 --d 0.1 --w0sq 1 --beta 1 --delta 1 --f 0.1 --direction both --steps 1000 \
  -o "$OUT/fig1_compare.csv" --plot docs/img/fig1_compare.png 2>"$OUT/fig1_compare.txt"
$R plot "$OUT/fig1_ode.csv" -o docs/img/fig1_ode.png --title 'Fig. 1: ODE, n=2, d=0.1, beta=1'
# Fig. 5 / 5a: beta = 20.
$R hb --d 0.1 --w0sq 1 --beta 20 --delta 1 --f 0.1 --omega 0.8:2.6:181 -o "$OUT/fig5_hb.csv" 2>"$OUT/fig5_hb.txt"
$R duffing --n 2 --d 0.1 --w0sq 1 --beta 20 --delta 1 --f 0.1 --omega 0.8:2.6:361 -o "$OUT/fig5_ode.csv" 2>"$OUT/fig5_ode.txt"
$R plot "$OUT/fig5_ode.csv" -o docs/img/fig5_ode.png --title 'Fig. 5: ODE up/down, beta=20'
# Table 1: HB at the table's frequencies.
$R hb --d 0.1 --w0sq 1 --beta 20 --delta 1 --f 0.1 --omega 1.0:1.0:1 -o "$OUT/t1_1.0.csv"
for w in 1.35 1.75 2.0 2.015 2.5; do
  $R hb --d 0.1 --w0sq 1 --beta 20 --delta 1 --f 0.1 --omega $w:$w:1 -o "$OUT/t1_$w.csv" 2>/dev/null
done
# Fig. 3-4: resonances and anti-resonances against delta.
for dl in 0.2 0.5 1.0 1.5 2.0 3.0; do
  $R duffing --n 2 --d 0.1 --w0sq 1 --beta 1 --delta $dl --f 0.1 --omega 0.8:3.2:241 --direction up \
    -o "$OUT/fig3_$dl.csv" 2>"$OUT/fig3_$dl.txt"
done
# Fig. 9b: n = 2..10, d = 0.05.
for n in 2 3 4 5 6 7 8 9 10; do
  $R duffing --n $n --d 0.05 --w0sq 1 --beta 1 --delta 1 --f 0.1 --omega 0.8:2.4:321 --direction up \
    -o "$OUT/fig9_$n.csv" 2>"$OUT/fig9_$n.txt"
done
# Fig. 9a and Fig. 10: chains n = 2, 5, 10, 20, 40, 60 (d = 0.05), circuit against the ODE.
# The circuit sweeps dominate (see docs/paper.md for wall times); CIRCUIT=0 skips them.
OUT="$OUT" R="$R" sh examples/chain_figures.sh
