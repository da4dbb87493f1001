#!/usr/bin/env bash
# Build the compile tree build/src from the pristine 3.8.0 tree, never touching the pristine copy:
#   1. stage = pristine src + src_ext/patches/*.patch (in order) + src_ext/*.{h,cpp} overlay
#      + src_ext/style_contact_model.whitelist, minus the files listed in EXCLUDE below;
#   2. regenerate style_*.h and style_contact_model.h (Make.sh style / Make.sh models);
#   3. sync stage -> build/src by content (rsync --checksum), so an unchanged file keeps its
#      mtime and make recompiles only what depends on the files that really changed.
set -euo pipefail
BUILD=${BUILD:-build}
PRISTINE="$BUILD/pristine/LIGGGHTS-PUBLIC-3.8.0/src"
STAGE="$BUILD/stage/src"
OUT="$BUILD/src"
die() { echo "prepare_tree: ERROR: $*" >&2; exit 1; }
[ -d "$PRISTINE" ] || die "no pristine tree at $PRISTINE (run make, which fetches it)."

# dump_mesh_vtk.cpp is the one VTK file of 3.8.0 not guarded by LAMMPS_VTK: it is dropped when
# no VTK 9 headers are installed or WITH_VTK=0 (all other *vtk* dumps compile to nothing then).
EXCLUDE=""
if [ "${WITH_VTK:-1}" != "1" ] || ! ls -d /usr/include/vtk-9* >/dev/null 2>&1; then
  EXCLUDE="dump_mesh_vtk.cpp dump_mesh_vtk.h"
fi

rm -rf "$BUILD/stage"; mkdir -p "$BUILD/stage"
cp -a "$PRISTINE" "$STAGE"; chmod -R u+w "$STAGE"
for p in src_ext/patches/*.patch; do
  [ -e "$p" ] || continue
  if ! patch -s -p1 -d "$BUILD/stage" --no-backup-if-mismatch -r - < "$p"; then
    die "patch $p does not apply to the pristine 3.8.0 tree. Check that the tree is LIGGGHTS-PUBLIC 3.8.0 and regenerate the patch (diff -u a/src/FILE b/src/FILE)."
  fi
done
for f in src_ext/*.h src_ext/*.cpp src_ext/kernels/*.h src_ext/style_contact_model.whitelist; do
  [ -e "$f" ] && cp "$f" "$STAGE/"
done
for f in $EXCLUDE; do rm -f "$STAGE/$f"; done
(
  cd "$STAGE"
  sh Make.sh style >/dev/null || exit 1
  # fixed version string, so that a rebuild does not recompile every file for a new date
  echo '#define LIGGGHTS_VERSION "PUBLIC 3.8.0 + geomech src_ext"' > version_liggghts.h
  sh Make.sh models >/dev/null || exit 1
) || die "Make.sh style/models failed in $STAGE"
mkdir -p "$OUT"
rsync -rc --delete "$STAGE/" "$OUT/"
echo "prepare_tree: $OUT ready ($(ls "$OUT"/*.cpp | wc -l) sources)"
