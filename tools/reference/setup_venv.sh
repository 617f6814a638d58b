#!/bin/bash
# Builds the throw-away reference virtualenv used to dump LIBERO's own numbers.
# Lives outside the repository. Pinned: robosuite 1.4.1, hf-libero 0.1.4 (no deps),
# mujoco 3.2.7 (robosuite 1.4.1 does not run on 3.17 unpatched; CEREBRA_MUJOCO=3.17.0 with
# libero_on_mujoco317.py for the cross-version check), numpy<2, bddl 1.0.1.
# Assets are not installed into the venv: the package's assets dir is linked to
# the setup cache ($CEREBRA_HOME/libero/assets), which holds LIBERO's tree byte for byte.
set -euo pipefail
CEREBRA_HOME=${CEREBRA_HOME:-$HOME/.cache/cerebra}
REF=${CEREBRA_REF:-$HOME/.cache/cerebra-ref}
WHEELS=${CEREBRA_WHEELS:-/tmp/wheels}   # optional local wheelhouse; else the package registry
VENV=${CEREBRA_REF_VENV:-$REF/venv}
MUJOCO=${CEREBRA_MUJOCO:-3.2.7}   # 3.17.0 for the cross-version check (run through libero_on_mujoco317.py)
PY=${PYTHON:-python3.11}
mkdir -p "$REF"
if [ ! -x "$VENV/bin/python" ]; then
  "$PY" -m venv "$VENV"
fi
P=$VENV/bin/pip
"$P" install --quiet --upgrade "pip<25"
"$P" install --quiet --find-links "$WHEELS" \
  "numpy==1.26.4" "mujoco==$MUJOCO" "scipy==1.11.4" "numba==0.59.1" "Pillow==10.3.0" \
  "opencv-python-headless==4.9.0.80" "termcolor==2.4.0" "bddl==1.0.1" "PyYAML==6.0.1" \
  "gymnasium==0.29.1" "easydict==1.13" "future==1.0.0" "cloudpickle==3.0.0" \
  "matplotlib==3.8.4"
# robosuite and LIBERO themselves, without their (heavy, unused) dependency lists.
if [ -d "$WHEELS" ] && ls "$WHEELS"/robosuite-1.4.1-*.whl "$WHEELS"/hf_libero-0.1.4-*.whl >/dev/null 2>&1; then
  "$P" install --quiet --no-deps --no-index --find-links "$WHEELS" "robosuite==1.4.1" "hf-libero==0.1.4"
else
  "$P" install --quiet --no-deps "robosuite==1.4.1" "hf-libero==0.1.4"
fi
SITE=$("$VENV/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')
ln -sfn "$CEREBRA_HOME/libero/assets" "$SITE/libero/libero/assets"
# LIBERO asks interactively for a config on first import; write one.
CONFIG=${CEREBRA_REF_CONFIG:-$REF/libero-config}
mkdir -p "$CONFIG"
cat > "$CONFIG/config.yaml" <<YAML
benchmark_root: $SITE/libero/libero
bddl_files: $CEREBRA_HOME/libero/bddl_files
init_states: $CEREBRA_HOME/libero/init_files
datasets: $REF/datasets
assets: $CEREBRA_HOME/libero/assets
YAML
echo "reference venv ready: $VENV (LIBERO_CONFIG_PATH=$CONFIG)"
