"""Writes the golden wire files the Rust tests compare against, with the real Python modules.

    $(setup_venv.sh openpi) make_golden.py openpi crates/policies/tests/golden
    $(setup_venv.sh rest)   make_golden.py rest   crates/policies/tests/golden

The request is the shape of openpi's LIBERO example with tiny images: two uint8 images (2x3x3,
bytes 0..17 and 100..117), an 8-D float64 state, a prompt. The reply is what a server sends: a
float32 (10, 7) action chunk, a numpy scalar and a nested timing dict.
"""

import json
import os
import sys

import numpy as np


def request():
    return {
        "observation/image": np.arange(18, dtype=np.uint8).reshape(2, 3, 3),
        "observation/wrist_image": (np.arange(18) + 100).astype(np.uint8).reshape(2, 3, 3),
        "observation/state": np.array([0.1, -0.2, 1.25, 3.0, -0.5, 0.001, 0.04, -0.04]),
        "prompt": "put the bowl on the plate",
    }


def reply():
    actions = (np.arange(70, dtype=np.float32).reshape(10, 7) - 35) / 40
    return {"actions": actions, "reward": np.float32(0.5),
            "server_timing": {"infer_ms": 12.5}}


def main():
    kind, out = sys.argv[1], sys.argv[2]
    os.makedirs(out, exist_ok=True)
    if kind == "openpi":
        from openpi_client import msgpack_numpy
        with open(os.path.join(out, "openpi_request.msgpack"), "wb") as f:
            f.write(msgpack_numpy.packb(request()))
        with open(os.path.join(out, "openpi_reply.msgpack"), "wb") as f:
            f.write(msgpack_numpy.packb(reply()))
    elif kind == "rest":
        import json_numpy
        r = request()
        body = {"image": r["observation/image"], "instruction": r["prompt"]}
        with open(os.path.join(out, "rest_request.json"), "w") as f:
            f.write(json_numpy.dumps(body))
        with open(os.path.join(out, "rest_reply.json"), "w") as f:
            f.write(json_numpy.dumps(reply()["actions"][0].astype(np.float64)))
    else:
        raise SystemExit(f"unknown kind {kind}")


if __name__ == "__main__":
    main()
