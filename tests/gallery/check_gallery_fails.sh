#!/usr/bin/env bash
# usage: check_gallery_fails.sh GALLERY FAKE_SHADELAB OUTDIR
# A shadelab command that fails stops tools/gallery with a non-zero status and shadelab's message,
# and leaves no manifest.
set -euo pipefail

(($# == 3)) || { echo "usage: check_gallery_fails.sh GALLERY FAKE_SHADELAB OUTDIR" >&2; exit 2; }
gallery=$1 fake=$2 out=$3

rm -rf -- "$out"
status=0
log=$(bash "$gallery" --tiny --out "$out" --bin "$fake" 2>&1) || status=$?
printf '%s\n' "$log"
((status != 0)) || { echo "FAIL: tools/gallery exited 0 although shadelab failed" >&2; exit 1; }
[[ $log == *"fake-shadelab-failure"* ]] || { echo "FAIL: shadelab's message is not in the output" >&2; exit 1; }
[[ ! -e $out/manifest.txt ]] || { echo "FAIL: a manifest was written after a failure" >&2; exit 1; }
echo "gallery: stopped with status $status on the failing render, as it should"
