"""A replay policy server speaking OpenVLA's REST deploy protocol, for tests and for checking a setup.

POST /act with a json_numpy body ({"image": uint8 HxWx3, "instruction": str, ...}); the reply is the
json_numpy array of actions: one action [7] (--horizon 1, OpenVLA) or a chunk [n, 7]. As the
deploy does, an exception is logged and answered with the JSON string "error" and status 200.
The demonstration cursor (replay_common.py) lives per connection (HTTP/1.1 keep-alive).

    python rest_replay_server.py --demo demo.json --port 8777 [--horizon 1] [--replan-steps 1]
        [--ignore-prompt] [--dump DIR] [--exit-after N] [--error-prompt P]
"""

import argparse
import http.server
import json
import os
import sys
import threading
import traceback

import json_numpy
import numpy as np

import replay_common


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--demo", required=True)
    ap.add_argument("--host", default="127.0.0.1")
    ap.add_argument("--port", type=int, default=8777)
    ap.add_argument("--horizon", type=int, default=1)
    ap.add_argument("--replan-steps", type=int, default=1)
    ap.add_argument("--ignore-prompt", action="store_true")
    ap.add_argument("--dump")
    ap.add_argument("--exit-after", type=int, default=0)
    ap.add_argument("--error-prompt", help="raise an exception on a query with this prompt")
    args = ap.parse_args()
    steps = replay_common.load(args.demo, args.ignore_prompt)
    lock = threading.Lock()
    total = {"queries": 0}

    class Handler(http.server.BaseHTTPRequestHandler):
        protocol_version = "HTTP/1.1"

        def setup(self):
            super().setup()
            self.cursor = replay_common.Cursor(steps, args.horizon, args.replan_steps,
                                               args.ignore_prompt)

        def log_message(self, *a):
            pass

        def reply(self, body):
            data = body.encode()
            self.send_response(200)
            self.send_header("Content-Type", "application/json")
            self.send_header("Content-Length", str(len(data)))
            self.end_headers()
            self.wfile.write(data)

        def do_GET(self):
            self.reply(json.dumps("OK"))

        def do_POST(self):
            n = int(self.headers.get("Content-Length", "0"))
            raw = self.rfile.read(n)
            with lock:
                total["queries"] += 1
                q = total["queries"]
            if args.exit_after and q >= args.exit_after:
                os._exit(9)
            try:
                payload = json_numpy.loads(raw)
                if "encoded" in payload:
                    payload = json_numpy.loads(payload["encoded"])
                if args.dump and q == 1:
                    replay_common.dump(payload, args.dump, 0)
                if args.error_prompt is not None and payload.get("instruction") == args.error_prompt:
                    raise ValueError(f"asked to fail on prompt {args.error_prompt!r}")
                chunk = self.cursor.next(payload.get("instruction", ""))
                action = chunk[0] if args.horizon == 1 else chunk
                self.reply(json_numpy.dumps(np.asarray(action, dtype=np.float64)))
            except Exception:
                traceback.print_exc()
                self.reply(json.dumps("error"))

    server = http.server.ThreadingHTTPServer((args.host, args.port), Handler)
    server.daemon_threads = True
    print(f"REST replay server on http://{args.host}:{args.port}/act ({len(steps)} steps)",
          file=sys.stderr, flush=True)
    server.serve_forever()


if __name__ == "__main__":
    main()
