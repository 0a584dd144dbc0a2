#!/usr/bin/env bash
# A stand-in for shadelab whose renders fail: `brdfs` lists one model, everything else is exit 1.
if [[ ${1-} == brdfs ]]; then
  printf 'lambert\n  Lambert (1760): the ideal diffuse reflector.\n'
  exit 0
fi
echo "shadelab: error: fake-shadelab-failure ($*)" >&2
exit 1
