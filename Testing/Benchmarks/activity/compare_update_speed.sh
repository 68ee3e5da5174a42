#!/usr/bin/env bash
# Same-run speed of two `neuroglow` binaries: `activity` median ms per update (new volume in,
# map out), CCA and GLM, on a simulated 64x64x22 slab (3.75 mm, 80 volumes) and a whole-brain
# 2.5 mm grid (72x86x60, 60 volumes), the two binaries alternating, two repeats each, so that
# the machine's drift hits both alike. Machines here differ by up to 2x: read the ratios.
# Usage: compare_update_speed.sh OLD_NEUROGLOW NEW_NEUROGLOW [DATA_DIR]
set -euo pipefail
old=$1 new=$2 data=${3:-$HOME/.cache/neuroglow/data}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
sim() { "$new" simulate --t1 "$data/ch2.nii.gz" --atlas "$data/aal.nii.gz" --labels Precentral_L,Precentral_R \
  --cnr 2 --quiet --out "$work/$1" "${@:2}" > /dev/null; }
sim slab --volumes 80
sim brain --volumes 60 --matrix 72,86,60 --voxel 2.5
for run in slab brain; do
  for method in cca glm; do
    for rep in 1 2; do
      for which in old new; do
        line=$("${!which}" activity "$work/$run/run.nii.gz" --period 40 --method $method --out "$work/m.nii.gz" 2>&1 |
          grep -o "update [0-9.]* ms median")
        echo "$run $method $which rep$rep: $line"
      done
    done
  done
done
