"""The `cerebra bench sim` workload on real LIBERO (robosuite 1.4.1, MuJoCo 3.2.7), as JSON.

Same task, same init row, same repeating 20-action sequence as the Rust bench:
control steps/s without rendering, with one and two cameras (agentview, robot0_eye_in_hand)
at 128 and 256 pixels, time of set_init_state, and the raw mj_step rate of the same model.

Usage: LIBERO_CONFIG_PATH=... MUJOCO_GL=egl python bench.py BDDL INIT --steps 100 > libero_bench.json
"""

import argparse
import json
import pickle
import time
import zipfile

import numpy as np


def actions():
    a = []
    for k in range(20):
        g = k // 5
        a.append([[0, 0, 0, 0, 0, 0, -1], [0.5, 0, 0, 0, 0, 0, -1], [0, 0.3, -0.5, 0, 0, 0.3, -1], [0, 0, 0, 0, 0, 0, 1]][g])
    return [np.array(x, dtype=np.float64) for x in a]


def main():
    from libero.libero.envs import OffScreenRenderEnv
    from libero.libero.envs.env_wrapper import ControlEnv
    import mujoco

    p = argparse.ArgumentParser()
    p.add_argument("bddl")
    p.add_argument("init")
    p.add_argument("--steps", type=int, default=100)
    args = p.parse_args()
    z = zipfile.ZipFile(args.init)
    row = pickle.loads(z.read([n for n in z.namelist() if n.endswith("data.pkl")][0]))[0]
    acts = actions()
    fig = []

    env = ControlEnv(bddl_file_name=args.bddl, has_offscreen_renderer=False, use_camera_obs=False)
    env.seed(0)
    env.reset()
    env.set_init_state(row)
    t = time.time()
    for k in range(args.steps):
        env.step(acts[k % 20])
    fig.append(["control, no rendering, 1 thread", args.steps / (time.time() - t), "control steps/s"])
    m, d = env.env.sim.model._model, env.env.sim.data._data
    n = args.steps * 25
    t = time.time()
    for _ in range(n):
        mujoco.mj_step(m, d)
    s = time.time() - t
    fig.append(["raw mj_step (physics limit)", args.steps / s, "control steps/s"])
    fig.append(["raw mj_step", n / s, "mj_step/s"])
    t = time.time()
    for _ in range(20):
        env.set_init_state(row)
    fig.append(["set_init_state(row)", (time.time() - t) / 20 * 1e3, "ms"])
    t = time.time()
    for _ in range(3):
        env.reset()
        env.set_init_state(row)
    fig.append(["reset from an init state", (time.time() - t) / 3 * 1e3, "ms"])
    env.close()

    for size in (128, 256):
        for cams in (["agentview"], ["agentview", "robot0_eye_in_hand"]):
            env = OffScreenRenderEnv(bddl_file_name=args.bddl, camera_heights=size, camera_widths=size, camera_names=cams)
            env.seed(0)
            env.reset()
            env.set_init_state(row)
            for k in range(3):  # warm up the GL context and JIT
                env.step(acts[k])
            steps = max(5, args.steps // 5)
            t = time.time()
            for k in range(steps):
                env.step(acts[k % 20])
            fig.append([f"control + {len(cams)} camera(s) {size}x{size}, LIBERO settings", steps / (time.time() - t), "control steps/s"])
            env.close()
    print(json.dumps({"mujoco": mujoco.__version__, "figures": [{"name": a, "value": b, "unit": c} for a, b, c in fig]}))


if __name__ == "__main__":
    main()
