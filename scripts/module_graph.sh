#!/usr/bin/env bash
# The module graph of docs/architecture.md, from the modules' own CMakeLists.txt: an edge A -> B
# where module A links mmt::B (solid: public, dashed: private), drawn after a transitive reduction
# (an edge implied by a longer path is left out), and beside each module the heavy libraries it
# keeps private. Needs graphviz (dot, tred): apt-get install graphviz. Writes
# docs/images/modules.dot and docs/images/modules.png.
set -euo pipefail
cd "$(dirname "$0")/.."
out=docs/images
mkdir -p "$out"
edges=$(mktemp)
libs=$(mktemp)
trap 'rm -f "$edges" "$libs"' EXIT
for cm in modules/*/CMakeLists.txt; do
  m=$(basename "$(dirname "$cm")")
  text=$(tr '\n' ' ' < "$cm" | grep -o 'mmt_add_module(NAME [a-z]*.*' | head -1)
  pub=$(grep -o 'PUBLIC_DEPS[^)]*' <<< "$text" | sed 's/PRIVATE_DEPS.*//' | grep -o 'mmt::[a-z]*' | sed 's/mmt:://' || true)
  priv=$(grep -o 'PRIVATE_DEPS[^)]*' <<< "$text" | grep -o 'mmt::[a-z]*' | sed 's/mmt:://' || true)
  for d in $pub; do echo "\"$d\" -> \"$m\";" >> "$edges"; done
  for d in $priv; do echo "\"$d\" -> \"$m\" [style=dashed];" >> "$edges"; done
  heavy=$(grep -o 'PRIVATE_DEPS[^)]*' <<< "$text" | grep -oiE 'mmt_pcl|CGAL::CGAL|VTK|Ceres::ceres|opencv_[a-z0-9]*|flann' | \
          sed -E 's/mmt_pcl/PCL/; s/CGAL::CGAL/CGAL/; s/Ceres::ceres/Ceres/; s/opencv_[a-z0-9]*/OpenCV/; s/flann/FLANN/; s/VTK.*/VTK/' | sort -u | tr '\n' ' ' || true)
  # Whole CMakeLists (VTK's libraries come in through a variable, PCL through an object library).
  grep -q 'VTK' "$cm" && heavy="$heavy VTK"
  grep -q 'pcl\|PCL' "$cm" && heavy="$heavy PCL"
  grep -q 'CGAL' "$cm" && heavy="$heavy CGAL"
  heavy=$(tr ' ' '\n' <<< "$heavy" | { grep -v '^$' || true; } | sort -u | tr '\n' ' ')
  if [[ -n $heavy ]]; then echo "\"$m\" [label=\"$m\\n${heavy% }\"];"; else echo "\"$m\";"; fi >> "$libs"
done
{
  echo 'digraph modules {'
  echo '  rankdir=BT; node [shape=box, style="rounded,filled", fillcolor="#eef3fb", fontname="Helvetica", fontsize=11];'
  echo '  edge [color="#51607a", arrowsize=0.6];'
  sort -u "$libs"
  sort -u "$edges"
  echo '}'
} | tred > "$out/modules.dot"
dot -Tpng -Gdpi=110 "$out/modules.dot" -o "$out/modules.png"
echo "wrote $out/modules.dot, $out/modules.png"
