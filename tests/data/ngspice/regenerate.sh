#!/bin/sh
# Regenerates the ngspice golden data in this folder. Needs ngspice 39
# (Debian: apt-get install ngspice) and the vendor models (TL082.mod,
# AD633.sub) in $RESONA_VENDOR_MODELS (default ../../../../shared/vendor-models).
#
# Each case runs as   ngspice -b CASE.cir   in a scratch folder holding the
# netlist and links to the vendor files (they are .included by bare name);
# the netlist's .control block writes the data files (print all / wrdata,
# 15 digits).
#
# duffing_pair_vendor.cir is netlists/duffing_pair_vendor.cir with a .control
# block inserted before .end (made here); only its last 10 of 100 drive
# periods are kept (t >= 90 T), the span the amplitude is measured over.
set -e
here=$(cd "$(dirname "$0")" && pwd)
root=$here/../../..
vendor=${RESONA_VENDOR_MODELS:-$root/../shared/vendor-models}
work=$(mktemp -d)
for f in TL082.mod AD633.sub; do ln -s "$vendor/$f" "$work/$f"; done

sed '/^\.end$/d' "$root/netlists/duffing_pair_vendor.cir" > "$here/duffing_pair_vendor.cir"
cat >> "$here/duffing_pair_vendor.cir" <<'CTRL'
.control
run
set wr_singlescale
set wr_vecnames
option numdgt=15
wrdata duffing_pair_vendor.full.txt v(v1) v(v2)
.endc
.end
CTRL

# chain10_vendor.cir is `resona gen chain --n 10 --d 0.05 --model vendor
# --periods 0` with the tolerances tightened (reltol=1e-6 vntol=1e-9), its
# .save line removed (so `print all` lists every node) and a .control block
# that prints the operating point (made here):
"$root/target/release/resona" gen chain --n 10 --d 0.05 --model vendor --periods 0 2>/dev/null \
    | sed '/^\.end$/d; /^\.save/d; s/^\.options reltol=1e-4 abstol=1e-6 pivrel=1e-6$/.options reltol=1e-6 vntol=1e-9 abstol=1e-6 pivrel=1e-6/' \
    > "$here/chain10_vendor.cir" || true
if [ -s "$here/chain10_vendor.cir" ]; then
cat >> "$here/chain10_vendor.cir" <<'CTRL'
.control
set numdgt=15
op
print all > chain10_vendor.op.txt
.endc
.end
CTRL
fi

# chain10_vendor_wNNN.cir (NNN = 104, 110: ω·RC = 1.04, 1.10) is `resona gen
# chain --n 10 --d 0.05 --model vendor --omega 1.NN --periods 300` at TMAX =
# T/200 (its own tolerances, RELTOL 1e-4) with a .control block writing v(v1)
# and v(v10); only the end of the 300 periods is kept (t >= 298.5 T), where
# the transient has settled on its orbit (made here):
for w in 104 110; do
wn=$(echo $w | sed 's/^1/1./')
"$root/target/release/resona" gen chain --n 10 --d 0.05 --model vendor --omega $wn --periods 300 2>/dev/null \
    | sed '/^\.end$/d; s|^\.tran .*$|.tran {T/200} {300*T} 0 {T/200}|' \
    > "$here/chain10_vendor_w$w.cir" || true
if [ -s "$here/chain10_vendor_w$w.cir" ]; then
cat >> "$here/chain10_vendor_w$w.cir" <<CTRL
.control
run
set wr_singlescale
set wr_vecnames
option numdgt=15
wrdata chain10_vendor_w$w.full.txt v(v1) v(v10)
.endc
.end
CTRL
fi
done

for case in tl082_inverting ad633_squarer ad633_squarer_tight ad633_dc duffing_pair_vendor \
    chain10_vendor chain10_vendor_w104 chain10_vendor_w110 jfet_temp jfet_temp_tran; do
    cp "$here/$case.cir" "$work/"
    # ngspice -b exits with 1 after a .control run ("no simulations run"); the
    # data files are checked for below instead.
    (cd "$work" && ngspice -b "$case.cir" > "$case.log" 2>&1) || true
done
cp "$work"/tl082_inverting.op.txt "$work"/tl082_inverting.tran.txt "$here/"
cp "$work"/ad633_squarer.op.txt "$work"/ad633_squarer.tran.txt "$work"/ad633_dc.txt "$here/"
cp "$work"/ad633_squarer_tight.op.txt "$work"/ad633_squarer_tight.tran.txt "$here/"
cp "$work"/chain10_vendor.op.txt "$here/"
cp "$work"/jfet_temp.op.txt "$work"/jfet_temp_tran.tran.txt "$here/"
# T = 2 pi R C / 1.08 with R = 10k, C = 96.4n
awk 'NR == 1 || $1 >= 90 * 6.283185307179586 * 9.64e-4 / 1.08 - 1e-9' \
    "$work/duffing_pair_vendor.full.txt" > "$here/duffing_pair_vendor.tran.txt"
# T = 2 pi R C / 1.NN
for w in 104 110; do
awk -v wn=$(echo $w | sed 's/^1/1./') 'NR == 1 || $1 >= 298.5 * 6.283185307179586 * 9.64e-4 / wn' \
    "$work/chain10_vendor_w$w.full.txt" > "$here/chain10_vendor_w$w.tran.txt"
done
ngspice -v 2>/dev/null | grep -i "ngspice-" | head -1 > "$here/ngspice-version.txt" || true
rm -rf "$work"
