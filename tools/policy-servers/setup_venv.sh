#!/bin/bash
# Builds (once) the throw-away virtualenv of a replay policy server and prints its python.
#   tools/policy-servers/setup_venv.sh openpi   -> $CEREBRA_HOME/venvs/openpi-replay
#   tools/policy-servers/setup_venv.sh rest     -> $CEREBRA_HOME/venvs/rest-replay
# Requirements are pinned with hashes (pip --require-hashes, no dependency resolution). A venv
# whose stamp matches its requirements file is reused as is, so after the first run nothing
# needs the network. Exit 3 when python3.11, venv or pip is missing (the tests then skip).
set -euo pipefail
KIND=${1:?usage: setup_venv.sh openpi|rest}
HERE=$(cd "$(dirname "$0")" && pwd)
REQ=$HERE/requirements-$KIND.txt
[ -f "$REQ" ] || { echo "no $REQ" >&2; exit 2; }
CEREBRA_HOME=${CEREBRA_HOME:-$HOME/.cache/cerebra}
VENV=$CEREBRA_HOME/venvs/$KIND-replay
PY=${PYTHON:-python3.11}
STAMP=$VENV/.cerebra-requirements.sha256
WANT=$(sha256sum "$REQ" | cut -d' ' -f1)
ready() { [ -x "$VENV/bin/python" ] && [ "$(cat "$STAMP" 2>/dev/null)" = "$WANT" ]; }
if ready; then
  echo "$VENV/bin/python"
  exit 0
fi
# One builder at a time (tests start servers in parallel); the others wait and reuse its venv.
mkdir -p "$CEREBRA_HOME/venvs"
exec 9>"$VENV.lock"
if command -v flock >/dev/null 2>&1; then flock 9; fi
if ready; then
  echo "$VENV/bin/python"
  exit 0
fi
command -v "$PY" >/dev/null 2>&1 || { echo "$PY not found" >&2; exit 3; }
"$PY" -c 'import venv, ensurepip' 2>/dev/null || { echo "$PY has no venv/ensurepip module" >&2; exit 3; }
rm -rf "$VENV.tmp"
"$PY" -m venv "$VENV.tmp" >&2
"$VENV.tmp/bin/python" -m pip --version >/dev/null 2>&1 || { echo "no pip in the new venv" >&2; exit 3; }
"$VENV.tmp/bin/python" -m pip install --quiet --disable-pip-version-check --no-deps \
  --only-binary=:all: --require-hashes -r "$REQ" >&2
echo "$WANT" > "$VENV.tmp/.cerebra-requirements.sha256"
rm -rf "$VENV"
mv "$VENV.tmp" "$VENV"
# A venv records its own path in its scripts; python itself runs from anywhere.
echo "$VENV/bin/python"
