#!/usr/bin/env bash
# usage: check_gallery.sh GALLERY SHADELAB OUTDIR
# Runs tools/gallery at its tiny size into a fresh OUTDIR, then checks that it wrote exactly the
# images this script expects (one contact sheet per model `shadelab brdfs` lists, and the fixed
# entries below), each a non-empty, valid PNG, listed in manifest.txt, with nothing else left there.
set -euo pipefail

(($# == 3)) || { echo "usage: check_gallery.sh GALLERY SHADELAB OUTDIR" >&2; exit 2; }
gallery=$1 bin=$2 out=$3

rm -rf -- "$out"
bash "$gallery" --tiny --out "$out" --bin "$bin"

fail=0
problem() { echo "FAIL: $*" >&2; fail=1; }

# What the gallery must have written, worked out here, not read from the script.
expected=()
while IFS= read -r line; do
  [[ -n $line && $line != [[:space:]]* ]] && expected+=("shading-$line.png")
done < <("$bin" brdfs)
models=${#expected[@]}
((models >= 10)) || problem "'shadelab brdfs' listed $models models; expected at least 10"
others=(sweep-ggx-roughness.png sweep-cook-torrance-m.png ray-ggx.png ray-blinn-phong.png
        plot-polar.png plot-polar-log.png plot-cartesian.png plot-lobe3d.png plot-slice.png plot-albedo.png)
expected+=("${others[@]}")

[[ -f $out/manifest.txt ]] || { echo "FAIL: no $out/manifest.txt" >&2; exit 1; }
mapfile -t listed <"$out/manifest.txt"
((${#listed[@]} == models + ${#others[@]})) ||
  problem "manifest lists ${#listed[@]} images; expected $models models + ${#others[@]} others = $((models + ${#others[@]}))"
missing=$(comm -23 <(printf '%s\n' "${expected[@]}" | sort) <(printf '%s\n' "${listed[@]}" | sort))
extra=$(comm -13 <(printf '%s\n' "${expected[@]}" | sort) <(printf '%s\n' "${listed[@]}" | sort))
[[ -z $missing ]] || problem "not in the manifest: ${missing//$'\n'/ }"
[[ -z $extra ]] || problem "in the manifest but not expected: ${extra//$'\n'/ }"

# Bytes [offset, offset + count) of a file as lowercase hex.
hex() { od -An -tx1 -j "$2" -N "$3" -- "$1" | tr -d ' \n'; }

for name in "${expected[@]}"; do
  f=$out/$name
  if [[ ! -f $f ]]; then problem "$name: not written"; continue; fi
  [[ -s $f ]] || { problem "$name: empty"; continue; }
  [[ $(hex "$f" 0 8) == 89504e470d0a1a0a ]] || { problem "$name: no PNG signature"; continue; }
  [[ $(hex "$f" 12 4) == 49484452 ]] || { problem "$name: no IHDR chunk first"; continue; }
  width=$((16#$(hex "$f" 16 4))) height=$((16#$(hex "$f" 20 4)))
  ((width > 0 && height > 0)) || problem "$name: ${width}x${height}"
  # Renders at the tiny size: 64 x 48 per panel (three for shading sheets, two for the ray tracer).
  case $name in
    shading-*) want=192x48 ;;
    ray-*) want=128x48 ;;
    sweep-*) want=64x48 ;;
    *) want=${width}x${height} ;;
  esac
  [[ ${width}x${height} == "$want" ]] || problem "$name: ${width}x${height}, expected $want"
done

# Nothing but the PNGs and the manifest (the EXRs go to a temporary folder).
shopt -s dotglob nullglob
for f in "$out"/*; do
  name=${f##*/}
  [[ $name == manifest.txt || " ${expected[*]} " == *" $name "* ]] || problem "unexpected file in $out: $name"
done

((fail == 0)) || exit 1
echo "gallery: ${#expected[@]} images ($models models), all valid PNGs"
