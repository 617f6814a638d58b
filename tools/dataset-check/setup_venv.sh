#!/bin/bash
# Builds (once) the throw-away virtualenv of the dataset checks and prints its python:
#   tools/dataset-check/setup_venv.sh   -> $CEREBRA_HOME/venvs/dataset-check
# Requirements are pinned with hashes (pip --require-hashes, no dependency resolution). A venv whose
# stamp matches the requirements file is reused. Exit 3 when python3.11, venv or pip is missing.
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
REQ=$HERE/requirements.txt
CEREBRA_HOME=${CEREBRA_HOME:-$HOME/.cache/cerebra}
VENV=$CEREBRA_HOME/venvs/dataset-check
PY=${PYTHON:-python3.11}
STAMP=$VENV/.cerebra-requirements.sha256
WANT=$(sha256sum "$REQ" | cut -d' ' -f1)
if [ -x "$VENV/bin/python" ] && [ "$(cat "$STAMP" 2>/dev/null)" = "$WANT" ]; then
  echo "$VENV/bin/python"
  exit 0
fi
command -v "$PY" >/dev/null 2>&1 || { echo "$PY not found" >&2; exit 3; }
"$PY" -c 'import venv, ensurepip' 2>/dev/null || { echo "$PY has no venv/ensurepip module" >&2; exit 3; }
mkdir -p "$CEREBRA_HOME/venvs"
rm -rf "$VENV.tmp"
"$PY" -m venv "$VENV.tmp" >&2
"$VENV.tmp/bin/python" -m pip install --quiet --disable-pip-version-check --no-deps \
  --only-binary=:all: --require-hashes -r "$REQ" >&2
echo "$WANT" > "$VENV.tmp/.cerebra-requirements.sha256"
rm -rf "$VENV"
mv "$VENV.tmp" "$VENV"
echo "$VENV/bin/python"
