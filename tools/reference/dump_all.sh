#!/bin/bash
# Dumps every task of every suite (rows given as $1, default 0,1) into $CEREBRA_REF/dumps.
set -u
REF=${CEREBRA_REF:-$HOME/.cache/cerebra-ref}
export LIBERO_CONFIG_PATH=$REF/libero-config MUJOCO_GL=${MUJOCO_GL:-egl}
ROWS=${1:-0,1}
for s in libero_spatial libero_object libero_goal libero_10 libero_90; do
  nice -n 10 "$REF/venv/bin/python" "$(dirname "$0")/dump.py" --suite "$s" --tasks all --rows "$ROWS" --xml --out "$REF/dumps" 2>&1 | grep -v "robosuite WARNING"
done
