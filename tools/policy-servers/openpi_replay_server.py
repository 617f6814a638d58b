"""A replay policy server speaking openpi's websocket protocol, for tests and for checking a setup.

It serves the actions of a recorded demonstration (see replay_common.py) instead of a model, with
the wire behaviour of openpi's own server: msgpack with numpy arrays through openpi-client's
msgpack_numpy, the metadata frame first, one reply per query with "actions" and "server_timing",
a text frame with the traceback and close code 1011 on an error, GET /healthz on the same port.

    python openpi_replay_server.py --demo demo.json --port 8000 [--horizon 10] [--replan-steps 5]
        [--ignore-prompt] [--dump DIR] [--exit-after N] [--error-prompt P]

--exit-after N makes the process die (exit code 9, no reply) on receiving its N-th query over all
connections: a server crash in the middle of an episode. --dump DIR writes the first query's
observation (obs-0.json with keys, shapes and dtypes; obs-0.npz with the arrays).
"""

import argparse
import asyncio
import http
import os
import sys
import time
import traceback

import numpy as np
from openpi_client import msgpack_numpy
import websockets.asyncio.server
import websockets.frames

import replay_common


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--demo", required=True)
    ap.add_argument("--host", default="127.0.0.1")
    ap.add_argument("--port", type=int, default=8000)
    ap.add_argument("--horizon", type=int, default=10)
    ap.add_argument("--replan-steps", type=int, default=5)
    ap.add_argument("--ignore-prompt", action="store_true")
    ap.add_argument("--dump")
    ap.add_argument("--exit-after", type=int, default=0)
    ap.add_argument("--error-prompt", help="raise an exception on a query with this prompt")
    ap.add_argument("--dtype", default="float64", help="dtype of the served actions")
    args = ap.parse_args()
    steps = replay_common.load(args.demo, args.ignore_prompt)
    total = {"queries": 0}
    metadata = {"server": "cerebra-replay", "steps": len(steps), "horizon": args.horizon}

    async def handler(ws):
        packer = msgpack_numpy.Packer()
        await ws.send(packer.pack(metadata))
        cursor = replay_common.Cursor(steps, args.horizon, args.replan_steps, args.ignore_prompt)
        prev_total = None
        while True:
            try:
                t0 = time.monotonic()
                raw = await ws.recv()
                total["queries"] += 1
                if args.exit_after and total["queries"] >= args.exit_after:
                    os._exit(9)
                obs = msgpack_numpy.unpackb(raw)
                if args.dump and total["queries"] == 1:
                    replay_common.dump(obs, args.dump, 0)
                t_infer = time.monotonic()
                if args.error_prompt is not None and obs.get("prompt") == args.error_prompt:
                    raise ValueError(f"asked to fail on prompt {args.error_prompt!r}")
                actions = cursor.next(obs.get("prompt", "")).astype(args.dtype)
                reply = {"actions": actions,
                         "server_timing": {"infer_ms": (time.monotonic() - t_infer) * 1000}}
                if prev_total is not None:
                    reply["server_timing"]["prev_total_ms"] = prev_total * 1000
                await ws.send(packer.pack(reply))
                prev_total = time.monotonic() - t0
            except websockets.ConnectionClosed:
                break
            except Exception:
                await ws.send(traceback.format_exc())
                await ws.close(code=websockets.frames.CloseCode.INTERNAL_ERROR,
                               reason="Internal server error. Traceback included in previous frame.")
                raise

    def health(connection, request):
        if request.path == "/healthz":
            return connection.respond(http.HTTPStatus.OK, "OK\n")
        return None

    async def serve():
        async with websockets.asyncio.server.serve(
                handler, args.host, args.port, compression=None, max_size=None,
                process_request=health) as server:
            print(f"openpi replay server on ws://{args.host}:{args.port} ({len(steps)} steps)",
                  file=sys.stderr, flush=True)
            await server.serve_forever()

    asyncio.run(serve())


if __name__ == "__main__":
    main()
