#!/usr/bin/env bash
# MSRC-12 (Fothergill, Mentis, Kohli & Nowozin, CHI 2012): fetch a copy, check every file's
# SHA-256 against scripts/msrc12.sha256, and import it as a jsl dataset.
#
#   scripts/get_msrc12.sh DEST            download into DEST/MicrosoftGestureDataset-RC, check, import
#   scripts/get_msrc12.sh --verify DEST   only check an existing DEST/MicrosoftGestureDataset-RC
#
# The copy is the public repository corazza/pose at a fixed commit (its folder
# MicrosoftGestureDataset-RC: data/*.csv + *.tagstream, the dataset's PDF and MATLAB code).
# The list holds 1187 files: 594 .tagstream and 593 .csv (P1_2_5_p04.csv is not in the
# list; the importer skips its tag file with --skip-bad). The data never go into this
# repository. The import writes DEST/msrc12-instances (6222 gesture instances).
set -euo pipefail
COMMIT=d480ab327de810810ee52cf5e1d4ac7666c6e6dc
URL="https://codeload.github.com/corazza/pose/tar.gz/${COMMIT}"
HERE="$(cd "$(dirname "$0")" && pwd)"
LIST="${HERE}/msrc12.sha256"

verify_only=0
if [ "${1:-}" = "--verify" ]; then verify_only=1; shift; fi
if [ $# -ne 1 ]; then
    echo "usage: $0 [--verify] DEST" >&2
    exit 2
fi
DEST="$1"

if [ "$verify_only" = 0 ]; then
    mkdir -p "$DEST"
    echo "downloading corazza/pose@${COMMIT:0:12} (MicrosoftGestureDataset-RC) into $DEST" >&2
    curl -fL "$URL" | tar -xz -C "$DEST" --strip-components=1 \
        "pose-${COMMIT}/MicrosoftGestureDataset-RC"
fi

echo "checking SHA-256 of $(wc -l < "$LIST") files" >&2
if ! (cd "$DEST" && sha256sum --quiet --strict -c "$LIST"); then
    echo "$0: error: $DEST: files differ from $LIST (see above)" >&2
    exit 1
fi
echo "all files match" >&2

if [ "$verify_only" = 0 ]; then
    JSL="${HERE}/../.venv/bin/jsl"
    [ -x "$JSL" ] || JSL=jsl
    "$JSL" import "$DEST/MicrosoftGestureDataset-RC" --format msrc12 --skip-bad \
        --out "$DEST/msrc12-instances"
fi
