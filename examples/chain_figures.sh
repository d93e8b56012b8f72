#!/bin/sh
# Fig. 9a and Fig. 10 of the reference paper: Q1(ω) of chains of n coupled Duffing cells
# (d = 0.05, ω0² = 1, β = 1, δ = 1, f = 0.1), the ideal-op-amp circuit (periodic steady state,
# trapezoidal, 200 steps per period, up sweep from rest) beside the ODE model (Eq. 1).
# Run from the repository root after `cargo build --release`.
#   NS="2 5 10" examples/chain_figures.sh      # only some chain lengths
#   CIRCUIT=0 examples/chain_figures.sh        # ODE curves only (seconds)
# Output: CSVs and timings in ${OUT:-out/paper}, plots in docs/img/.
set -e
R=${R:-target/release/resona}
OUT=${OUT:-out/paper}
NS=${NS:-"2 5 10 20 40 60"}
CIRCUIT=${CIRCUIT:-1}
PAR="--d 0.05 --w0sq 1 --beta 1 --delta 1 --f 0.1"
ODE_GRID=0.8:2.4:641
CIRCUIT_GRID=0.8:2.4:65
STEPS=200
mkdir -p "$OUT" docs/img

# Q1 of one or more `duffing` CSVs (same grid) joined into one CSV, one column per chain length.
join_q1() {
  dst=$1
  shift
  header="sweep,omega"
  awk -F, 'NR > 1 { print $1 "," $2 }' "$OUT/ode_n$1.csv" >"$dst.tmp"
  for n in "$@"; do
    awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "Q1") c = i; next } { print $c }' \
      "$OUT/ode_n$n.csv" >"$dst.col"
    paste -d, "$dst.tmp" "$dst.col" >"$dst.tmp2"
    mv "$dst.tmp2" "$dst.tmp"
    header="$header,Q1_n$n"
  done
  { echo "$header"; cat "$dst.tmp"; } >"$dst"
  rm -f "$dst.tmp" "$dst.col"
}

for n in $NS; do
  # The ODE model on a fine grid (spacing 0.0025 resolves the n = 60 modes, ~0.03 apart).
  $R duffing --n "$n" $PAR --omega $ODE_GRID --direction up -o "$OUT/ode_n$n.csv" \
    2>"$OUT/ode_n$n.txt"
  if [ "$CIRCUIT" = 1 ]; then
    # The circuit: generated ideal-op-amp chain, every cell probed, ODE on the same grid.
    $R gen chain --n "$n" $PAR --periods 0 -o "$OUT/chain$n.cir"
    probes=$(seq -s, -f 'v(v%g)' 1 "$n")
    start=$(date +%s)
    $R compare "$OUT/chain$n.cir" --source VDRV --omega $CIRCUIT_GRID --probe "$probes" --n "$n" \
      $PAR --direction up --steps $STEPS -o "$OUT/compare_n$n.csv" 2>"$OUT/compare_n$n.txt"
    echo "wall time $(($(date +%s) - start)) s" >>"$OUT/compare_n$n.txt"
    # Circuit Q1 under the column name Q1, so that it overlays the ODE's Q1.
    awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "Q1_circuit") c = i;
                       print "sweep,omega,Q1"; next } { print $1 "," $2 "," $c }' \
      "$OUT/compare_n$n.csv" >"$OUT/circuit_n$n.csv"
    $R plot "$OUT/ode_n$n.csv" "$OUT/circuit_n$n.csv" --y Q1 --width 1000 --height 500 \
      -o "docs/img/fig10_n$n.png" --title "Fig. 10: Q1, n = $n: circuit (markers) and ODE (line)"
  fi
done

# Fig. 9a: the ODE's Q1 for the short and the long chains.
if [ "$NS" = "2 5 10 20 40 60" ]; then
  join_q1 "$OUT/fig9a_short.csv" 2 5 10
  join_q1 "$OUT/fig9a_long.csv" 20 40 60
  $R plot "$OUT/fig9a_short.csv" --y Q1_n2 Q1_n5 Q1_n10 --width 1000 --height 500 \
    -o docs/img/fig9a_short.png --title 'Fig. 9a: ODE Q1, n = 2, 5, 10 (d = 0.05, up sweep)'
  $R plot "$OUT/fig9a_long.csv" --y Q1_n20 Q1_n40 Q1_n60 --width 1000 --height 500 \
    -o docs/img/fig9a_long.png --title 'Fig. 9a: ODE Q1, n = 20, 40, 60 (d = 0.05, up sweep)'
fi
