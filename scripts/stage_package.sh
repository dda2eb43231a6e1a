# Sourced by scripts/package.sh and scripts/release.sh.
stage_package() {  # stage_package BUILD_DIR DEST: the staged add-on without caches, with python_version.txt
  local build=$1 dest=$2
  rm -rf "$dest"
  mkdir -p "$dest"
  # options_schema.json: the refine options for a module that does not load (addon/options.py).
  cp "$build"/addon/segrefine/*.py "$build"/addon/segrefine/_segrefine*.so "$build"/addon/segrefine/blender_manifest.toml \
    "$build"/addon/segrefine/options_schema.json "$dest"/
  local so py
  so=$(basename "$dest"/_segrefine*.so)
  py=$(echo "$so" | sed -n 's/.*cpython-\([0-9]\)\([0-9]*\).*/\1.\2/p')
  echo "$py" >"$dest/python_version.txt"
  echo "$py"
}
