"""The Python side of `cargo run --release -p cerebra-policies --example wire_bench`: the same
query through PyPI openpi-client's WebsocketClientPolicy (msgpack_numpy encode, round trip,
decode), median milliseconds printed.

    $(setup_venv.sh openpi) bench_client.py PORT SIDE QUERIES
"""

import sys
import time

import numpy as np
from openpi_client import websocket_client_policy


def main():
    port, side, n = int(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3])
    i = np.arange(side * side * 3, dtype=np.int64)
    obs = {
        "observation/image": ((i * 31 + 1) % 256).astype(np.uint8).reshape(side, side, 3),
        "observation/wrist_image": ((i * 31 + 2) % 256).astype(np.uint8).reshape(side, side, 3),
        "observation/state": np.full(8, 0.1),
        "prompt": "put the bowl on the plate",
    }
    client = websocket_client_policy.WebsocketClientPolicy(host="127.0.0.1", port=port)
    for _ in range(10):
        client.infer(obs)
    times = []
    for _ in range(n):
        t = time.perf_counter()
        out = client.infer(obs)
        times.append((time.perf_counter() - t) * 1000)
        assert out["actions"].shape == (10, 7)
    times.sort()
    print(f"{times[len(times) // 2]:.4f}")


if __name__ == "__main__":
    main()
