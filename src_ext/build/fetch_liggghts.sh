#!/usr/bin/env bash
# Obtain the pristine LIGGGHTS-PUBLIC 3.8.0 tree under build/pristine/LIGGGHTS-PUBLIC-3.8.0.
# Default: Debian's `liggghts` source package (orig tarball, sha256-verified), fetched with
# apt-get source through a private deb-src list derived from this machine's own apt sources.
# Alternative: LIGGGHTS_SRC=/path/to/LIGGGHTS-PUBLIC (a user's checkout; copied, never modified).
set -euo pipefail
BUILD=${BUILD:-build}
DEST="$BUILD/pristine/LIGGGHTS-PUBLIC-3.8.0"
TARBALL=liggghts_3.8.0+repack1.orig.tar.xz
SHA256=c18721d9a870c5170f03b91e4f1ffe13335c66ed1f0ff2c64ebd3be91c37867a
die() { echo "fetch_liggghts: ERROR: $*" >&2; exit 1; }

if [ -n "${LIGGGHTS_SRC:-}" ]; then
  [ -d "$LIGGGHTS_SRC/src" ] || die "LIGGGHTS_SRC=$LIGGGHTS_SRC has no src/ folder; point it at the top of a LIGGGHTS-PUBLIC checkout."
  [ -f "$LIGGGHTS_SRC/src/pair_gran.cpp" ] || die "LIGGGHTS_SRC=$LIGGGHTS_SRC/src has no pair_gran.cpp: not a LIGGGHTS tree."
  ver=$(cat "$LIGGGHTS_SRC/src/version_liggghts.txt" 2>/dev/null || echo unknown)
  [ "$ver" = "3.8.0" ] || echo "fetch_liggghts: WARNING: $LIGGGHTS_SRC reports version '$ver', the project's patches target 3.8.0." >&2
  rm -rf "$DEST"; mkdir -p "$(dirname "$DEST")"
  cp -a "$LIGGGHTS_SRC" "$DEST"
  echo "fetch_liggghts: copied user tree $LIGGGHTS_SRC -> $DEST"
  exit 0
fi

DL="$BUILD/download"
mkdir -p "$DL"
if [ ! -f "$DL/$TARBALL" ]; then
  APT="$BUILD/apt"
  mkdir -p "$APT/parts" "$APT/lists/partial" "$APT/cache/archives/partial"
  src_files=$(ls /etc/apt/sources.list.d/*.sources 2>/dev/null || true)
  : > "$APT/parts/debsrc.sources"
  # deb822 sources: copy the Debian main-archive stanzas with Types: deb-src
  for f in $src_files; do
    awk 'BEGIN{RS="";ORS="\n\n"} /URIs:[^\n]*\/debian(\/)?(\n|$)/ && /Types:[^\n]*deb/ {gsub(/Types:[^\n]*/,"Types: deb-src"); print}' "$f" >> "$APT/parts/debsrc.sources"
  done
  # one-line sources.list entries
  if [ -f /etc/apt/sources.list ]; then
    grep -E '^deb [^#]*/debian/? ' /etc/apt/sources.list | sed 's/^deb /deb-src /' > "$APT/parts/debsrc.list" || true
  fi
  [ -s "$APT/parts/debsrc.sources" ] || [ -s "$APT/parts/debsrc.list" ] || \
    die "found no Debian archive entry in /etc/apt/sources.list(.d) to derive a deb-src entry from; use make LIGGGHTS_SRC=/path/to/LIGGGHTS-PUBLIC."
  APTO=(-o Dir::Etc::sourcelist=/dev/null -o "Dir::Etc::sourceparts=$PWD/$APT/parts"
        -o "Dir::State::Lists=$PWD/$APT/lists" -o "Dir::Cache=$PWD/$APT/cache")
  apt-get "${APTO[@]}" -q update >"$APT/update.log" 2>&1 || die "apt-get update for the deb-src list failed (see $APT/update.log)."
  # The Debian packaging tarball (-9.debian.tar.xz) is not served (404): apt-get reports a failure
  # although the .dsc and the orig tarball arrive. We rely on the orig tarball and its checksum.
  (cd "$DL" && apt-get "${APTO[@]}" source --download-only liggghts >apt-source.log 2>&1) || true
  [ -f "$DL/$TARBALL" ] || die "apt-get source did not deliver $TARBALL (see $DL/apt-source.log). Supply a tree with make LIGGGHTS_SRC=/path/to/LIGGGHTS-PUBLIC."
fi
got=$(sha256sum "$DL/$TARBALL" | cut -d' ' -f1)
if [ "$got" != "$SHA256" ]; then
  die "$DL/$TARBALL has sha256 $got, expected $SHA256 (corrupt or different upstream). Delete it and rerun make, or use LIGGGHTS_SRC."
fi
rm -rf "$BUILD/pristine"; mkdir -p "$BUILD/pristine"
tar -C "$BUILD/pristine" -xf "$DL/$TARBALL" || die "cannot unpack $DL/$TARBALL"
[ -f "$DEST/src/pair_gran.cpp" ] || die "unpacked tarball has no LIGGGHTS-PUBLIC-3.8.0/src/pair_gran.cpp"
chmod -R a-w "$DEST"
echo "fetch_liggghts: verified $TARBALL (sha256 ok) -> $DEST"
