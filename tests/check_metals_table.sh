#!/bin/sh
# Re-derives the measured-metal table from the spectral data (tools/derive_metals.py) and checks
# that src/shading/metals_data.cpp is exactly its output. Skips (exit 77) without the data.
# Usage: check_metals_table.sh SOURCE_DIR ASSETS_DIR
src=$1 assets=$2
if ! command -v python3 >/dev/null 2>&1 || [ ! -f "$assets/spectra/metals_complex_ior.csv" ]; then
  echo "SKIP: python3 or $assets/spectra not available"
  exit 77
fi
out=$(mktemp)
python3 "$src/tools/derive_metals.py" "$assets/spectra" > "$out" || { rm -f "$out"; exit 1; }
if ! cmp -s "$out" "$src/src/shading/metals_data.cpp"; then
  echo "src/shading/metals_data.cpp is not the output of tools/derive_metals.py; regenerate it"
  diff "$out" "$src/src/shading/metals_data.cpp"
  rm -f "$out"
  exit 1
fi
rm -f "$out"
echo "metals table matches the spectral data"
