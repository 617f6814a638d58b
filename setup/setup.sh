#!/usr/bin/env bash
# Sets up everything Cerebra needs, without root, into a per-user cache:
# MuJoCo 3.17.0's shared library, LIBERO's assets, BDDL and init files, and the
# robosuite Panda models (see setup/lock.json). Idempotent and offline after the
# first run. Also writes .cargo/config.toml (ignored by git) so that plain
# `cargo build` / `cargo test` in this clone find and load libmujoco.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(dirname "$here")

command -v python3 >/dev/null 2>&1 || {
  echo "error: python3 is missing" >&2
  echo "hint: setup needs Python 3.8 or newer with pip, only to download pinned wheels (Debian: apt-get install python3 python3-pip)" >&2
  exit 2
}
python3 -m pip --version >/dev/null 2>&1 || {
  echo "error: pip is missing for $(command -v python3)" >&2
  echo "hint: Debian: apt-get install python3-pip; or python3 -m ensurepip --user" >&2
  exit 2
}
command -v cargo >/dev/null 2>&1 || {
  echo "error: cargo is missing" >&2
  echo "hint: install a Rust toolchain (rustup); Cerebra builds with stable Rust" >&2
  exit 2
}
# The mesh simplifier the renderer uses (meshoptimizer) is C++, compiled with the workspace.
command -v "${CXX:-c++}" >/dev/null 2>&1 || command -v g++ >/dev/null 2>&1 || command -v clang++ >/dev/null 2>&1 || {
  echo "error: no C++ compiler (c++, g++ or clang++; or set CXX)" >&2
  echo "hint: Debian/Ubuntu: apt-get install g++" >&2
  exit 2
}

root=$(python3 "$here/fetch.py")
lib="$root/mujoco-3.17.0/lib"

# Offscreen rendering needs EGL with Mesa (llvmpipe works without a GPU or display).
if ! ldconfig -p 2>/dev/null | grep -q 'libEGL.so.1'; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
    echo "setup: installing EGL (libegl1 libegl-mesa0 libgl1-mesa-dri)" >&2
    apt-get update -qq && apt-get install -y -qq libegl1 libegl-mesa0 libgl1-mesa-dri >/dev/null
  else
    echo "warning: libEGL.so.1 not found; simulation works but offscreen rendering will not" >&2
    echo "hint: Debian/Ubuntu: apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri" >&2
  fi
fi

mkdir -p "$repo/.cargo"
cfg="$repo/.cargo/config.toml"
want=$(cat <<CFG
# Written by setup/setup.sh; ignored by git. Points mujoco-rs at the cached MuJoCo.
[env]
MUJOCO_DYNAMIC_LINK_DIR = "$lib"
CEREBRA_HOME = "$root"

[build]
rustflags = ["-C", "link-arg=-Wl,-rpath,$lib"]
rustdocflags = ["-C", "link-arg=-Wl,-rpath,$lib"]
CFG
)
if [ ! -f "$cfg" ] || [ "$(cat "$cfg")" != "$want" ]; then
  printf '%s\n' "$want" > "$cfg"
fi
echo "$root"
