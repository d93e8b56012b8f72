#!/bin/sh
# Regenerates every ngspice golden of the conformance decks in this folder.
# Needs ngspice 39 (Debian: apt-get install ngspice); CI never runs it, the
# goldens are committed.
#
#   tests/decks/regenerate.sh            # every case
#   tests/decks/regenerate.sh ac/rc_lowpass meas/tran   # only these
#
# The decks are copied, with netlists/models, into a scratch folder that
# mirrors the repository (so relative .include/.lib paths resolve) and run
# there with `ngspice -b`. A deck stays what a user feeds Resona: where
# ngspice needs a .control block to write data, this script makes a wrapper
# (CASE.ng.cir in the scratch folder: the deck without its .end line, then
# the control lines below, then quit and .end: without quit, ngspice -b runs
# the deck's analyses a second time after the control block when it has .meas
# lines). Kinds of golden:
#
#   wr  CASE 'VECTORS' ['LINES']  wrapper: LINES; run; wrdata CASE.txt VECTORS
#                                 (set wr_singlescale, wr_vecnames, numdgt=15:
#                                 one scale column, a header line of names,
#                                 16 significant digits)
#   pr  CASE 'VECTORS' ['LINES']  wrapper: LINES; run; print VECTORS > CASE.txt
#                                 (".op" results: lines "name = value")
#   out CASE                      the deck as it is: ngspice -b CASE.cir; its
#                                 stdout (and stderr after a line
#                                 "--- stderr ---") -> CASE.out, without the
#                                 lines that change from run to run (timings,
#                                 memory, dates)
#   ctl CASE [FILES]              the deck has its own .control block: like
#                                 out, and every data file it writes (FILES,
#                                 names relative to the deck) is kept
#
# The .step decks (LTspice-only), a .temp list, the .dc sweeps ngspice 39
# lacks (DEC/OCT/LIST) and decks ngspice rejects but can run in an equivalent
# form get their references from equivalent runs: see steps, dcpts and wrv
# below, and README.md.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT INT TERM
mkdir -p "$work/tests" "$work/netlists"
cp -R "$here" "$work/tests/decks"
cp -R "$root/netlists/models" "$work/netlists/models"
only=" $* "
failed=0
drop=

want() {
    [ "$only" = "  " ] && return 0
    case "$only" in *" $1 "*) return 0 ;; esac
    return 1
}

# Drops what changes between runs: timings, memory figures, the date line of
# .print tables, the progress reports of long runs ("Reference value : t");
# squeezes runs of blank lines.
clean() {
    sed -e '/^Note: No compatibility mode selected!/d' \
        -e '/Total analysis time/d' -e '/Total elapsed time/d' \
        -e '/DRAM/d' -e '/program size/d' -e '/pages = /d' -e '/^Stack = /d' \
        -e '/[A-Z][a-z][a-z] [A-Z][a-z][a-z] [ 0-9][0-9] [0-9][0-9]:[0-9][0-9]:[0-9][0-9]  *[0-9][0-9][0-9][0-9] *$/d' \
        -e 's/ *Reference value : *[-+.0-9e]*//g' -e 's/\r//g' \
        -e 's/[ 	]*$//' | cat -s
}

dir_of() { printf '%s\n' "$work/tests/decks/$(dirname "$1")"; }

# wrapper CASE LINES: writes CASE.ng.cir (the deck, its .end replaced by a
# .control block holding LINES).
wrapper() {
    d=$(dir_of "$1"); b=$(basename "$1")
    sed '/^\.[eE][nN][dD][ 	]*$/d' "$d/$b.cir" > "$d/$b.ng.cir"
    {
        echo '.control'
        echo 'set wr_singlescale'
        echo 'set wr_vecnames'
        echo 'set numdgt=15'
        echo 'option numdgt=15'
        printf '%s\n' "$2"
        echo 'quit'
        echo '.endc'
        echo '.end'
    } >> "$d/$b.ng.cir"
}

# run_ng DIR FILE LOG: ngspice -b exits 1 after a .control run ("no
# simulations run") and 0 after some fatal errors, so its status is not used;
# the outputs are checked instead.
run_ng() { (cd "$1" && ngspice -b "$2" > "$3.stdout" 2> "$3.stderr") || true; }

keep() { # keep SRC DEST: copies a data file, or reports it missing
    if [ -s "$1" ]; then cp "$1" "$2"; else
        echo "regenerate.sh: $(basename "$2") was not written (ngspice's output above)" >&2
        failed=1
    fi
}

show_log() { # show_log DIR/NAME: prints a failed run's output
    echo "---- $1" >&2; cat "$1.stdout" "$1.stderr" >&2 || true
}

# notes DIR/NAME: repeats ngspice's warnings and errors of a wrapper run
notes() {
    grep -ih 'warning\|error\|stepping\|too small\|singular\|failed' "$1.stdout" "$1.stderr" \
        | grep -v "can't parse '[0-9]*': ignored" | head -n 12 | sed "s|^|    $(basename "$1"): |" >&2 || true
}

wr() {
    want "$1" || return 0
    wr_run "$@"
}

wr_run() {
    d=$(dir_of "$1"); b=$(basename "$1")
    wrapper "$1" "${3:-}
run
wrdata $b.txt $2"
    run_ng "$d" "$b.ng.cir" "$d/$b.ng"
    notes "$d/$b.ng"
    [ -s "$d/$b.txt" ] || show_log "$d/$b.ng"
    keep "$d/$b.txt" "$here/$1.txt"
}

# wrv CASE SUFFIX 'DROP' 'NETLIST' 'VECTORS': the reference of a deck ngspice
# 39 rejects, from an equivalent deck: the lines matching the extended regular
# expression DROP removed, NETLIST lines (separated by a literal \n) added
# before .end; then as wr, into CASE$SUFFIX.txt.
wrv() {
    want "$1" || return 0
    c=$1; d=$(dir_of "$1"); b=$(basename "$1")
    grep -Ev "$3" "$d/$b.cir" \
        | awk -v net="$4" '/^\.[eE][nN][dD][ \t]*$/ && !done { print net; done = 1 } { print }' \
        > "$d/$b$2.cir"
    wr_run "$(dirname "$c")/$b$2" "$5"
}

# wrm CASE SUFFIX 'LINES' 'VECTORS': a variant of a deck made by control LINES
# before run (altermod ...), as wr, into CASE$SUFFIX.txt.
wrm() {
    want "$1" || return 0
    c=$1; d=$(dir_of "$1"); b=$(basename "$1")
    cp "$d/$b.cir" "$d/$b$2.cir"
    wr_run "$(dirname "$c")/$b$2" "$4" "$3"
}

pr() {
    want "$1" || return 0
    d=$(dir_of "$1"); b=$(basename "$1")
    wrapper "$1" "${3:-}
run
print $2 > $b.txt"
    run_ng "$d" "$b.ng.cir" "$d/$b.ng"
    notes "$d/$b.ng"
    [ -s "$d/$b.txt" ] || show_log "$d/$b.ng"
    keep "$d/$b.txt" "$here/$1.txt"
}

# since CASE TMIN: keeps only the rows of CASE.txt whose scale is >= TMIN
# (and the header line), where a long run matters only at its end
since() {
    want "$1" || return 0
    awk -v t="$2" 'NR == 1 || $1 + 0 >= t + 0' "$here/$1.txt" > "$work/since.txt"
    mv "$work/since.txt" "$here/$1.txt"
}

# stdout_golden DIR/NAME DEST: cleaned stdout, then stderr if any
stdout_golden() {
    clean < "$1.stdout" > "$2"
    clean < "$1.stderr" > "$1.stderr.clean"
    if grep -q '[^[:space:]]' "$1.stderr.clean"; then
        echo '--- stderr ---' >> "$2"
        cat "$1.stderr.clean" >> "$2"
    fi
}

out() {
    want "$1" || return 0
    d=$(dir_of "$1"); b=$(basename "$1")
    run_ng "$d" "$b.cir" "$d/$b"
    stdout_golden "$d/$b" "$here/$1.out"
}

ctl() {
    want "$1" || return 0
    c=$1; shift
    d=$(dir_of "$c"); b=$(basename "$c")
    run_ng "$d" "$b.cir" "$d/$b"
    stdout_golden "$d/$b" "$here/$c.out"
    for f in "$@"; do keep "$d/$f" "$here/$(dirname "$c")/$f"; done
}

if want version; then
    { ngspice -v 2>&1
      dpkg-query -W -f='Debian package: ${Package} ${Version}\n' ngspice 2>/dev/null || true
    } > "$here/ngspice-version.txt"
fi

# dcpts CASE SOURCE 'VALUES' 'VECTORS': the reference of a .dc sweep ngspice
# 39 lacks (DEC, OCT, LIST): the deck without its .dc line, then one
# operating point per value (alter SOURCE dc = VALUE; op), in one ngspice
# run (VALUES plain numbers, no scale suffixes); CASE.txt is a wrdata-like
# table: the sweep value ("v-sweep" or "i-sweep", as ngspice names a .dc
# scale) and VECTORS, 16 digits.
dcpts() {
    want "$1" || return 0
    c=$1; d=$(dir_of "$1"); b=$(basename "$1"); src=$2; vals=$3; vecs=$4
    lines=""
    for v in $vals; do
        lines="$lines
alter $src dc = $v
op
print $vecs >> $b.pts"
    done
    wrapper "$1" "$lines"
    sed -i '2,${/^\.[dD][cC][ 	]/d; /^\.[pP][rR][iI][nN][tT][ 	]/d; }' "$d/$b.ng.cir"
    rm -f "$d/$b.pts"
    run_ng "$d" "$b.ng.cir" "$d/$b.ng"
    notes "$d/$b.ng"
    [ -s "$d/$b.pts" ] || show_log "$d/$b.ng"
    case $src in [iI]*) scale=i-sweep ;; *) scale=v-sweep ;; esac
    set -- $vecs
    n=$#
    awk -v n="$n" -v scale="$scale" -v names="$vecs" -v vals="$vals" '
        BEGIN { nv = split(vals, val, " "); printf " %-22s", scale
                k = split(names, nm, " "); for (i = 1; i <= k; i++) printf " %-22s", nm[i]
                printf "\n" }
        { x[++m] = $3 }
        END { if (m != n * nv) { print "dcpts: " m " values for " nv " points" > "/dev/stderr"; exit 1 }
              for (p = 1; p <= nv; p++) { printf "% .15e ", val[p] + 0
                  for (i = 1; i <= n; i++) printf "% .15e ", x[(p - 1) * n + i]
                  printf "\n" } }' "$d/$b.pts" > "$d/$b.txt" || failed=1
    keep "$d/$b.txt" "$here/$c.txt"
}

# steps CASE SUFFIX 'COLUMNS' 'VECTORS' POINT...: references for the runs of an
# LTspice .step (or a PSpice .temp list) made of equivalent single runs. Each
# POINT is "VALUES|NETLIST|CONTROL": VALUES fill the first COLUMNS, NETLIST
# lines (separated by a literal \n) go into the deck in place of its .step
# lines (and of the lines matching the extended regular expression $drop, if
# set), CONTROL lines run before "run". With VECTORS
# set, each run prints them (16 digits); without, the .meas results of each
# run are collected as ngspice prints them (7 digits; "failed" if failed).
# CASE$SUFFIX.txt: a header line, then one row per POINT.
steps() {
    want "$1" || return 0
    c=$1; d=$(dir_of "$1"); b=$(basename "$1"); sfx=$2; cols=$3; vecs=$4; shift 4
    rows="$work/$b$sfx.rows"; : > "$rows"; names=""
    k=0
    for pt in "$@"; do
        k=$((k + 1))
        vals=${pt%%|*}; rest=${pt#*|}; net=${rest%%|*}; ctl=${rest#*|}
        v="$d/$b.step$k"
        sed '2,${/^\.[sS][tT][eE][pP][ 	]/d;}' "$d/$b.cir" | { if [ -n "$drop" ]; then grep -Ev "$drop"; else cat; fi; } > "$v.cir"
        # the point's netlist lines go before .end
        awk -v net="$net" '/^\.[eE][nN][dD][ \t]*$/ && !done { print net; done = 1 } { print }' "$v.cir" > "$v.tmp"
        sed '/^\.[eE][nN][dD][ 	]*$/d' "$v.tmp" > "$v.ng.cir"
        {
            echo '.control'; echo 'set numdgt=15'
            printf '%s\n' "$ctl" | sed 's/\\n/\n/g'
            echo 'run'
            [ -n "$vecs" ] && echo "print $vecs > $b.step$k.pts"
            echo 'quit'; echo '.endc'; echo '.end'
        } >> "$v.ng.cir"
        run_ng "$d" "$b.step$k.ng.cir" "$v.ng"
        notes "$v.ng"
        if [ -n "$vecs" ]; then
            [ -s "$v.pts" ] || { show_log "$v.ng"; failed=1; }
            names=$(awk '{ printf "%s ", $1 }' "$v.pts")
            line=$(awk '{ printf "% .15e ", $3 }' "$v.pts")
        else
            # each measure once (ngspice may print them twice), in order
            awk '/^[A-Za-z_][A-Za-z0-9_]* *= / && $1 != "Stack" { print $1, $3 }
                 / failed!$/ { print $3, "failed" }' "$v.ng.stdout" "$v.ng.stderr" \
                | awk '!seen[$1]++' > "$v.pts"
            names=$(awk '{ printf "%s ", $1 }' "$v.pts")
            line=$(awk '{ printf "%s ", $2 }' "$v.pts")
        fi
        echo "$vals $line" >> "$rows"
    done
    { echo "$cols $names"; cat "$rows"; } | awk '{ for (i = 1; i <= NF; i++) printf " %-22s", $i; printf "\n" }' \
        | sed 's/ *$//' > "$here/$c$sfx.txt"
    drop=
}

# geom START STOP N RATIO (plain numbers): START * RATIO^(k/N) up to STOP
# (DEC: RATIO 10, OCT: RATIO 2), as PSpice and LTspice place the points
geom() {
    awk -v a="$1" -v b="$2" -v n="$3" -v r="$4" 'BEGIN {
        m = int(n * log(b / a) / log(r) + 0.5)
        for (k = 0; k <= m; k++) printf "%.15g ", a * r ^ (k / n) }'
}

# ---------------------------------------------------------------- the cases

# 1. .op semantics
pr op/dc_value 'v(1) v(2) v(3) v(4) i(V1) i(V2) i(V3)'
wr op/dc_value_tran 'v(1) v(2)'

# 2. .ac
wr ac/rc_lowpass 'vm(out) vp(out) vdb(out) vr(out) vi(out) mag(i(V1)) ph(i(V1)) real(i(V1)) imag(i(V1))'
wr ac/rlc_bandpass 'vm(out) vp(out) vdb(out) vr(out) vi(out) mag(i(V1)) ph(i(V1)) db(i(V1)) real(i(V1)) imag(i(V1))'
wr ac/integrator 'vm(out) vp(out) vdb(out) vr(out) vi(out) mag(i(VIN)) ph(i(VIN))'
wr ac/linear_pair 'vm(v1) vp(v1) vr(v1) vi(v1) vm(v2) vp(v2) vr(v2) vi(v2)'


# 3. .dc
wr dc/vsweep 'v(2) v(3) i(V1)'
wr dc/isweep_diode 'v(a)'
wr dc/nested 'v(out)'
wr dc/temp_diode 'v(a)'
wr dc/resistor_sweep 'v(2)'
dcpts dc/dec_diode I1 "$(geom 1e-9 1e-2 5 10)" 'v(a)'
dcpts dc/oct V1 "$(geom 0.125 8 2 2)" 'v(2)'
dcpts dc/list I1 '-1e-3 0 0.5e-3 2e-3 5e-3' 'v(1)'


# 4. .meas
out meas/tran

out meas/ac
out meas/dc

out meas/failing
out meas/dc_isweep


# 5. .four
out four/pure_sine
out four/clipped_sine
wr four/clipped_sine 'v(out) v(in)'
since four/clipped_sine 1.99e-3


# 6. .temp
out temp/temp_list
pr temp/tc_resistor 'v(1) v(2) v(3) v(4)'
out temp/tc_comma

drop='^\.temp' steps temp/temp_list .temps 'temp' 'v(1) v(2)' '0|.temp 0|' '25|.temp 25|' '50|.temp 50|'


# 7. LTspice .step: equivalent single runs (see steps above)
set --
for r in 1 2 3 4 5 6 7 8 9 10; do set -- "$@" "${r}e3|.param R=${r}k|"; done
steps step/param_lin '' 'R' '' "$@"
set --
for f in $(geom 1 1000 10 10); do set -- "$@" "$f|.param f=$f|"; done
steps step/param_dec '' 'f' '' "$@"
steps step/temp '' 'temp' 'v(a) v(r)' '-40|.temp -40|' '15|.temp 15|' '70|.temp 70|' '125|.temp 125|'
set --
for v in 0 1 2 3 4 5; do set -- "$@" "$v||alter V1 dc = $v"; done
steps step/source '' 'V1' 'v(a) i(V1)' "$@"
set --
for c in $(geom 1e-9 4e-9 2 2); do for r in 1e3 2e3 5e3; do set -- "$@" "$r $c|.param R=$r C=$c|"; done; done
steps step/nested '' 'R C' '' "$@"
steps step/model_param '' 'N' 'v(a)' '1||altermod DMOD N = 1' '1.5||altermod DMOD N = 1.5' '2||altermod DMOD N = 2'


# 8. .control subset
ctl control/analog_computer analog_computer.txt
ctl control/vectors
ctl control/linearize_fft
ctl control/meas_control
ctl control/alter_runs
ctl control/ic_command


# 9. devices: MOSFET levels 1-3
wr mos/l1_outchar 'i(VDS)'
wr mos/l2_outchar 'i(VDS)'
wr mos/l3_outchar 'i(VDS)'

wr mos/l1_geometry 'i(VDS)'
wr mos/l1_temp 'i(VDS)'
wr mos/l1_inverter 'v(in) v(out) i(VDD)'
wr mos/l2_inverter 'v(in) v(out) i(VDD)'
wr mos/l3_inverter 'v(in) v(out) i(VDD)'
wr mos/l1_amp_ac 'vm(out) vp(out)'


# 9. devices: switches
out switch/s_relaxation
out switch/w_modes


# 9. devices: coupled inductors
wr coupled/transformer 'vm(s) vp(s) vr(s) vi(s) real(i(V1)) imag(i(V1))'
wr coupled/three_coupled 'vr(b) vi(b) vr(c) vi(c) real(i(V1)) imag(i(V1))'
out coupled/k_multi
wrv coupled/k_multi .pairs '^K1 ' 'K12 L1 L2 0.9\nK23 L2 L3 0.9\nK13 L1 L3 0.9' 'vr(b) vi(b) vr(c) vi(c)'


# 9. devices: passive model cards
pr passive/r_model 'v(r1) v(r2) v(r3) v(r4) v(r5) v(r6) v(r7) v(r8)'
wr passive/cl_model 'vr(c1) vi(c1) vr(c2) vi(c2) vr(c3) vi(c3) vr(c4) vi(c4) vr(l5) vi(l5) vr(l6) vi(l6) vr(l7) vi(l7)'
wr passive/pspice_forms 'vr(r1) vr(c1) vi(c1) vr(l1) vi(l1)'
out passive/value_first

out coupled/transformer_tran
wr coupled/transformer_tran 'v(in) v(s)'
since coupled/transformer_tran 4e-3


# 9. devices: BJT
wr bjt/ccs 'vr(c1) vi(c1) vr(c2) vi(c2) vdb(c1) vdb(c2)'
wr bjt/amp_ac 'vdb(out) vp(out) vr(out) vi(out)'
wrm bjt/amp_ac .noptf 'altermod qamp ptf = 0' 'vdb(out) vp(out) vr(out) vi(out)'
out bjt/amp_tran
wr bjt/amp_tran 'v(out)'
since bjt/amp_tran 3.99e-3
out bjt/phase_shift


# 10. sources and expressions
wr sources/am 'v(a) v(b)'
wr sources/sffm 'v(a) v(b)'
out sources/trrandom
wr expr/bfunc_dc 'v(o01) v(o02) v(o03) v(o04) v(o05) v(o06) v(o07) v(o08) v(o09) v(o10) v(o11) v(o12) v(o13) v(o14) v(o15) v(o16) v(o17) v(o18) v(o19) v(o20) v(o21) v(o22) v(o23) v(o24) v(o25) v(o26) v(o27) v(o28)'
pr expr/bfunc_edges 'v(e01) v(e02) v(e03) v(e04) v(e05) v(e06) v(e07) v(e08) v(e09) v(e10) v(e11) v(e12)'
out expr/ltspice_functions
out expr/logic_ops
wr expr/ddt_time 'v(s) v(o1) v(o2) v(o3) v(c) v(o4)'
wr expr/temper 'v(o1) v(t)'
wr expr/nonlinear_rc 'v(b) v(c)'
pr expr/params 'v(b) v(c) v(d) v(e) i(V1)'


# 11. .if/.elseif/.else/.endif
pr cond/if_netlist 'v(out)'
drop='^\.param MODE' steps cond/if_netlist .modes 'MODE FINE' 'v(out)' \
    '1 1|.param MODE=1 FINE=1|' '2 1|.param MODE=2 FINE=1|' '3 0|.param MODE=3 FINE=0|' '3 1|.param MODE=3 FINE=1|'
pr cond/if_lib 'v(a)'
drop='^\.(param HOT|lib models.lib)' steps cond/if_lib .corners 'corner HOT' 'v(a)' \
    'typ 1|.param HOT=1\n.lib models.lib typ|' 'slow 0|.param HOT=0\n.lib models.lib slow|' 'slow 1|.param HOT=1\n.lib models.lib slow|'


# 12. PSpice digital-gate E/G forms
wr digital/gates_e 'v(o1) v(o2) v(o3) v(o4) v(o5)'
out digital/gates_g

out digital/gates_table


# 13. convergence on real decks
wr conv/opamp_chain_uic 'v(o1) v(o2) v(o3) v(vcc)'
wr conv/jfet_opamp_uic 'v(in) v(a) v(b)'
wr conv/rossler_uic 'v(x) v(y) v(z)'
out conv/ln_nan
out conv/pow_half
wr conv/negative_cap 'v(in) v(n)'
wr conv/negative_cap_ac 'vr(n) vi(n)'


# real decks: several analyses and features together
out real/sallen_key
drop='^\.(op|tran|print|meas tran)' steps real/sallen_key .ac 'analysis' '' 'ac||'
out real/duffing_pair

exit $failed
