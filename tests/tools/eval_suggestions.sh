#!/usr/bin/env bash
# Issue 27's table: defect suggestions on the fast wall and on the true wall
# (unwrapped on the fast wall's axis) of simulated flights, scored against the
# simulator's truth by flue_suggest_eval. About 3 min a flight here.
#   tests/tools/eval_suggestions.sh OUT_DIR      (the table: OUT_DIR/log.txt)
set -u
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
B=${FLUE_BUILD_DIR:-$repo/build}
out=${1:?usage: tests/tools/eval_suggestions.sh OUT_DIR}
for preset in industrial mockup; do
  for seed in 2 5; do
    d=$out/$preset-$seed
    mkdir -p $d
    echo "== $preset seed $seed" >> $out/log.txt
    /usr/bin/time -f "simulate %e s" $B/app/flue -q simulate --preset $preset --frames 300 --size 960x600 --seed $seed --out $d/f >> $d/log.txt 2>&1
    /usr/bin/time -f "fast %e s" $B/app/flue -q fast $d/f --truth $d/f/ground_truth/trajectory.csv --out $d/fast >> $d/log.txt 2>&1
    $B/app/flue -q unwrap $d/fast/mesh_textured.obj --cone --mm-per-px 4 --out $d/wall_fast --no-dzi >> $d/log.txt 2>&1
    $B/app/flue -q unwrap $d/f/ground_truth/mesh.ply --mm-per-px 4 --axis-from $d/wall_fast/wall.json --out $d/wall_true --no-dzi >> $d/log.txt 2>&1
    for w in wall_fast wall_true; do
      $B/tests/flue_suggest_eval $d/$w $d/f/ground_truth/defects.json > $d/$w.eval 2>&1
      grep -v "    found" $d/$w.eval >> $out/log.txt
    done
    rm -rf $d/f/mav0 $d/wall_true/colour.tif
  done
done
echo done >> $out/log.txt
