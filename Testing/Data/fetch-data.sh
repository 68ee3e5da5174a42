#!/usr/bin/env bash
# Fetch NeuroGlow's real test data from Debian packages into a cache outside the source tree.
# Packages are downloaded, not installed (apt-get download + dpkg -x), and every file is
# checked against manifest.tsv by sha256. Idempotent: files already present and correct are kept.
# Usage: fetch-data.sh [CACHE_DIR]   (default: $NEUROGLOW_DATA or ~/.cache/neuroglow/data)
# Prints the cache directory on its last line.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
cache=${1:-${NEUROGLOW_DATA:-$HOME/.cache/neuroglow/data}}
mkdir -p "$cache"
manifest="$here/manifest.tsv"

verify() { # name sha -> 0 if the cached file exists with that hash
  [ -f "$cache/$1" ] && [ "$(sha256sum "$cache/$1" | cut -d' ' -f1)" = "$2" ]
}

missing_pkgs=()
while IFS=$'\t' read -r pkg path name sha; do
  case "$pkg" in ''|'#'*) continue ;; esac
  verify "$name" "$sha" || missing_pkgs+=("$pkg")
done < "$manifest"

if [ ${#missing_pkgs[@]} -gt 0 ]; then
  work=$(mktemp -d)
  trap 'rm -rf "$work"' EXIT
  mapfile -t pkgs < <(printf '%s\n' "${missing_pkgs[@]}" | sort -u)
  echo "fetch-data: downloading ${pkgs[*]}" >&2
  # apt-get download writes into the current directory; _apt must be able to write there.
  chmod 777 "$work"
  (cd "$work" && apt-get download "${pkgs[@]}" >/dev/null 2>&1) || {
    apt-get update >/dev/null 2>&1 || true
    (cd "$work" && apt-get download "${pkgs[@]}" >/dev/null)
  }
  for deb in "$work"/*.deb; do dpkg -x "$deb" "$work/root"; done
  while IFS=$'\t' read -r pkg path name sha; do
    case "$pkg" in ''|'#'*) continue ;; esac
    verify "$name" "$sha" && continue
    [ -f "$work/root/$path" ] || { echo "fetch-data: $pkg has no $path" >&2; exit 1; }
    cp "$work/root/$path" "$cache/$name.part" && mv "$cache/$name.part" "$cache/$name"
  done < "$manifest"
fi

status=0
while IFS=$'\t' read -r pkg path name sha; do
  case "$pkg" in ''|'#'*) continue ;; esac
  if ! verify "$name" "$sha"; then
    echo "fetch-data: $name from $pkg does not match its sha256 in manifest.tsv" >&2
    status=1
  fi
done < "$manifest"
[ $status -eq 0 ] || exit $status
echo "$cache"
