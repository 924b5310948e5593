#!/bin/sh
# Fills fuzz/corpus/<target>/ with seed inputs from the repository's assets and
# ../shared/testdata (small files whole, large ones cut to their first 16 KiB of lines).
set -eu
cd "$(dirname "$0")"
T=../../shared/testdata
mkdir -p corpus/stl corpus/obj corpus/script corpus/project corpus/dmis_roundtrip
cp ../assets/*.stl corpus/stl/ 2>/dev/null || true
for f in "$T"/parts/*.stl "$T"/nist/*.stl; do
  [ -f "$f" ] || continue
  n=$(basename "$f")
  if [ "$(wc -c < "$f")" -le 70000 ]; then cp "$f" corpus/stl/"$n"; else head -c 16384 "$f" > corpus/stl/"$n".head; fi
done
for f in "$T"/parts/*.obj; do
  [ -f "$f" ] || continue
  head -c 16384 "$f" | sed '$d' > corpus/obj/"$(basename "$f")".head
done
printf 'v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\nf 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2/1 3/2 7/3 6/4\nf 3//1 4//1 8//1 7//1\nf -8 -4 -1 -5\n' > corpus/obj/cube.obj
cp ../assets/*.ron corpus/script/ 2>/dev/null || true
# A plan as `hvcmm replay` writes it (the demo session), if the binary is built.
if [ -x ../target/debug/hvcmm ]; then
  out=$(mktemp -d)
  ../target/debug/hvcmm replay ../assets/demo_session.ron --out "$out" > /dev/null
  cp "$out"/plan.ron corpus/project/plan.ron
  cp "$out"/program.dmi corpus/dmis_roundtrip/program.dmi
  rm -r "$out"
fi
head -c 64 /dev/urandom > corpus/dmis_roundtrip/random0
