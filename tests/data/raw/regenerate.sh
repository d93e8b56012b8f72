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
ngspice -v 2>&1 | sed -n '2p' > "$here/ngspice-version.txt"
dpkg-query -W -f='Debian package: ngspice ${Version}\n' ngspice >> "$here/ngspice-version.txt" 2>/dev/null || true
