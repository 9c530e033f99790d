#!/usr/bin/env bash
# Builds the Debian package from the build tree and checks its metadata and contents.
set -euo pipefail
build=$1; out=$2
rm -rf "$out"; mkdir -p "$out"
cpack --config "$build/CPackConfig.cmake" -B "$out" -G DEB >"$out/cpack.log" 2>&1 ||
  { cat "$out/cpack.log"; exit 1; }
deb=$(ls "$out"/burrow_*_amd64.deb)
depends=$(dpkg-deb -f "$deb" Depends)
for need in ffmpeg libgl1-mesa-dri qt6-qpa-plugins libqt6widgets6 libvtk9.1 libhdf5; do
  grep -q "$need" <<<"$depends" || { echo "Depends lacks $need: $depends"; exit 1; }
done
contents=$(dpkg-deb -c "$deb")
for path in ./usr/bin/burrow ./usr/bin/burrow-cli ./usr/lib/burrow/libburrow-core.so.0 \
            ./usr/share/applications/org.burrow.Burrow.desktop \
            ./usr/share/metainfo/org.burrow.Burrow.metainfo.xml \
            ./usr/share/icons/hicolor/scalable/apps/org.burrow.Burrow.svg \
            ./usr/share/mime/packages/org.burrow.Burrow.xml; do
  grep -qE " ${path}( -> .*)?\$" <<<"$contents" || { echo "package lacks $path"; exit 1; }
done
echo "ok: $deb"
