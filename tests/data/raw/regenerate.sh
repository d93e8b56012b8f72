#!/bin/sh
# Regenerates the ngspice raw files of this folder from rc.cir with ngspice 39
# (Debian: apt-get install ngspice). CI never runs it; the files are committed.
#
#   tran_binary.raw   ngspice -b -r (binary, ngspice's default)
#   tran_ascii.raw    the same run written with `set filetype=ascii`
#   ac_binary.raw     .ac dec 5 1 1k (complex), binary
#   ac_ascii.raw      the same, ASCII
#   dc_binary.raw     .dc V1 0 1 0.25, binary
#   multi.raw         op, tran and ac of one session in one file (set appendwrite),
#                     binary: three plots
#
# From the conformance decks of tests/decks (the deck as it is, run in a .control
# wrapper that also writes the same run's vectors with wrdata at 16 significant
# digits, set numdgt=15, for the reader's tests to match to the last digit):
#
#   deck_tran_binary.raw + deck_tran.wrdata.txt  op/dc_value_tran.cir (save v(2))
#   deck_ac_{binary,ascii}.raw + deck_ac.wrdata.txt   ac/rc_lowpass.cir (complex;
#                     wrdata writes each complex vector as two columns, re and im)
#   deck_dc_{binary,ascii}.raw + deck_dc.wrdata.txt   dc/vsweep.cir
#
# ltspice_*.raw are not ngspice's: ltspice_gen.py writes them (see README.md).
#
# Each run's stdout/stderr is dropped; ngspice's version is in ngspice-version.txt.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT INT TERM
cd "$work"
deck() { sed '/^\.[eE][nN][dD][ 	]*$/d' "$here/rc.cir" | sed '/^\.tran/d'; }
run() { ngspice -b "$1" > /dev/null 2>&1; }
cp "$here/rc.cir" rc.cir
ngspice -b -r tran_binary.raw rc.cir > /dev/null 2>&1
{ deck; cat <<'END'
.control
set filetype=ascii
tran 0.1m 2m
write tran_ascii.raw
ac dec 5 1 1k
write ac_ascii.raw
set filetype=binary
write ac_binary.raw
dc V1 0 1 0.25
write dc_binary.raw
quit
.endc
.end
END
} > wrap.cir
run wrap.cir
{ deck; cat <<'END'
.control
set filetype=binary
set appendwrite
op
write multi.raw
tran 0.1m 2m
write multi.raw
ac dec 5 1 1k
write multi.raw
quit
.endc
.end
END
} > multi.cir
run multi.cir
for f in tran_binary tran_ascii ac_binary ac_ascii dc_binary multi; do
    cp "$f.raw" "$here/$f.raw"
done
decks=$here/../../decks
# CASE DECK 'CONTROL LINES' 'WRDATA VECTORS' 'FILETYPES'
from_deck() {
    { sed '/^\.[eE][nN][dD][ 	]*$/d' "$decks/$2.cir"; cat <<END
.control
set wr_singlescale
set wr_vecnames
set numdgt=15
$3
run
END
      for t in $5; do echo "set filetype=$t"; echo "write $1_$t.raw"; done
      cat <<END
wrdata $1.wrdata.txt $4
quit
.endc
.end
END
    } > "$1.ng.cir"
    run "$1.ng.cir"
    for t in $5; do cp "$1_$t.raw" "$here/$1_$t.raw"; done
    cp "$1.wrdata.txt" "$here/$1.wrdata.txt"
}
from_deck deck_tran op/dc_value_tran 'save v(2)' 'v(2)' binary
from_deck deck_ac ac/rc_lowpass '' 'v(out) i(v1)' 'binary ascii'
from_deck deck_dc dc/vsweep '' 'v(2) v(3) i(v1)' 'binary ascii'
python3 "$here/ltspice_gen.py" "$here"
ngspice -v 2>&1 | sed -n '2p' > "$here/ngspice-version.txt"
dpkg-query -W -f='Debian package: ngspice ${Version}\n' ngspice >> "$here/ngspice-version.txt" 2>/dev/null || true
