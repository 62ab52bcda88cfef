#!/usr/bin/env bash
# ibrac-decode, the client side, must link no VTK, ITK, Qt, OpenCV (via OpenImageIO) or model
# renderer: checked on its dynamic dependencies. Usage: decoder_deps.sh IBRAC_DECODE
set -u
deps=$(ldd "$1") || { echo "ldd failed"; exit 1; }
bad=$(echo "$deps" | grep -iE 'vtk|itk|qt5|qt6|opencv|OpenImageIO|gdcm' || true)
if [ -n "$bad" ]; then
  echo "ibrac-decode links what a client must not need:"
  echo "$bad"
  exit 1
fi
echo "ibrac-decode links $(echo "$deps" | wc -l) libraries, none of VTK, ITK, Qt, OpenCV, OpenImageIO"
# The model renderer is a static library: its symbols must not be in the binary either.
if nm -C "$1" 2>/dev/null | grep -q 'vol::RayCaster'; then
  echo "ibrac-decode contains the model renderer"
  exit 1
fi
