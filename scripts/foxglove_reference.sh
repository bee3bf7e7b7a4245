#!/usr/bin/env bash
# Refetches tests/data/foxglove_studio_base/ (README there) from npm: the layout test's copy of Foxglove
# Studio 1.48.0's code. Needs npm; checks each package's integrity before copying.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
data="$here/tests/data/foxglove_studio_base"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cd "$work"
fetch() {  # package@version, folder, integrity
    local tarball
    tarball="$(npm pack --silent "$1")"
    [ "sha512-$(openssl dgst -sha512 -binary "$tarball" | base64 -w0)" = "$3" ] || { echo "$1: integrity differs" >&2; exit 1; }
    mkdir -p "$2" && tar xzf "$tarball" -C "$2" --strip-components 1
}
fetch @foxglove/studio-base@1.48.0 studio "$(sed -n 's/.*studio-base`.*| `\(sha512-[^`]*\)`.*/\1/p' "$data/README.md")"
fetch react-mosaic-component@5.3.0 mosaic "$(sed -n 's/.*react-mosaic-component`.*| `\(sha512-[^`]*\)`.*/\1/p' "$data/README.md")"
cd "$data"
find studio-base-1.48.0 react-mosaic-component-5.3.0 -type f | while read -r kept; do
    from="${kept/#studio-base-1.48.0/$work/studio}"
    from="${from/#react-mosaic-component-5.3.0/$work/mosaic}"
    cp "$from" "$kept"
done
echo "refreshed $(find studio-base-1.48.0 react-mosaic-component-5.3.0 -type f | wc -l) files in $data"
