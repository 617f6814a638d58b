"""Dump LIBERO's own numbers for Cerebra's fidelity tests.

Runs inside the reference virtualenv built by setup_venv.sh (robosuite 1.4.1, hf-libero 0.1.4,
mujoco 3.2.7). For each (task, init row) it builds a fresh environment, calls seed(0), reset(),
set_init_state(row) -- the benchmark flow -- and records, after loading and again after the fixed
action sequence (actions.json):

  nq, nv; per BDDL object and fixture: world pos and quat (wxyz) of `<name>_main`;
  eef pos (grip site), eef quat xyzw (right_hand body), gripper qpos, arm joint qpos;
  every goal atom's value and the conjunction; every (:init) atom's value;
  fixture body_pos/body_quat as sampled at reset (they come from numpy's MT19937 stream);
  the qpos reset() sampled (before the init row replaces it), so samplers can be compared.

One JSON file per (task, row) goes to --out. Optionally writes the compiled MJCF and an
agentview render (image order, top row first) per task.

Usage:
  LIBERO_CONFIG_PATH=... MUJOCO_GL=egl python dump.py --suite libero_spatial --tasks 0,1 --rows 0,1 --out DIR
"""

import argparse
import glob
import json
import os
import pickle
import sys
import time
import zipfile

import numpy as np

HOME = os.environ.get("CEREBRA_HOME", os.path.expanduser("~/.cache/cerebra"))


def load_init_rows(path):
    with zipfile.ZipFile(path) as z:
        name = [n for n in z.namelist() if n.endswith("data.pkl")][0]
        return np.asarray(pickle.loads(z.read(name)), dtype=np.float64)


def task_files(suite):
    return sorted(glob.glob(os.path.join(HOME, "libero", "bddl_files", suite, "*.bddl")))


def r(v):
    return [float(x) for x in np.asarray(v).ravel()]


def measure(env, names):
    e = env.env
    sim = e.sim
    m, d = sim.model._model, sim.data._data
    import mujoco

    out = {"objects": {}}
    for n in names:
        bid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, n + "_main")
        if bid < 0:
            continue
        out["objects"][n] = {"pos": r(d.xpos[bid]), "quat_wxyz": r(d.xquat[bid])}
    sid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "gripper0_grip_site")
    hid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "robot0_right_hand")
    out["eef_pos"] = r(d.site_xpos[sid])
    q = d.xquat[hid]
    out["eef_quat_xyzw"] = [float(q[1]), float(q[2]), float(q[3]), float(q[0])]
    out["gripper_qpos"] = r(d.qpos[7:9])
    out["joint_pos"] = r(d.qpos[0:7])
    atoms = []
    ok = True
    for atom in e.parsed_problem["goal_state"]:
        v = bool(e._eval_predicate(atom))
        ok = ok and v
        atoms.append({"pred": atom[0], "args": list(atom[1:]), "value": v})
    out["goal"] = {"atoms": atoms, "success": ok}
    init_atoms = []
    for atom in e.parsed_problem["initial_state"]:
        try:
            v = bool(e._eval_predicate(atom))
        except Exception as exc:  # some init atoms name things predicates cannot take
            v = None
        init_atoms.append({"pred": atom[0], "args": list(atom[1:]), "value": v})
    out["init_atoms"] = init_atoms
    out["qpos"] = r(d.qpos)
    out["ncon"] = int(d.ncon)
    return out


def dump_one(bddl, suite, row, actions, args):
    from libero.libero.envs import OffScreenRenderEnv
    from libero.libero.envs.env_wrapper import ControlEnv
    import mujoco

    task = os.path.basename(bddl)[: -len(".bddl")]
    init_path = os.path.join(HOME, "libero", "init_files", suite, task + ".pruned_init")
    rows = load_init_rows(init_path)
    t0 = time.time()
    if args.render:
        env = OffScreenRenderEnv(
            bddl_file_name=bddl, camera_heights=args.size, camera_widths=args.size
        )
    else:
        env = ControlEnv(
            bddl_file_name=bddl, has_offscreen_renderer=False, use_camera_obs=False
        )
    env.seed(0)
    env.reset()
    e = env.env
    m = e.sim.model._model
    reset_qpos = r(e.sim.data._data.qpos)
    fixtures = {}
    for n in list(e.fixtures_dict.keys()):
        bid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, n + "_main")
        if bid >= 0:
            fixtures[n] = {"body_pos": r(m.body_pos[bid]), "body_quat": r(m.body_quat[bid])}
    names = list(e.objects_dict.keys()) + list(e.fixtures_dict.keys())
    obs = env.set_init_state(rows[row])
    rec = {
        "suite": suite,
        "task": task,
        "row": row,
        "problem": e.parsed_problem["problem_name"],
        "nq": int(m.nq),
        "nv": int(m.nv),
        "rows_in_file": int(rows.shape[0]),
        "fixture_bodies": fixtures,
        "reset_qpos": reset_qpos,
        "loaded": measure(env, names),
    }
    if args.render:
        img = obs["agentview_image"][::-1]  # LIBERO gives bottom row first
        from PIL import Image

        os.makedirs(args.out, exist_ok=True)
        Image.fromarray(img).save(os.path.join(args.out, f"{suite}__{task}__row{row}__agentview.png"))
        t1 = time.time()
        n = 5
        for _ in range(n):
            env.env.sim.forward()
            env.env._get_observations(force_update=True)
        rec["render_ms_per_step_two_cameras"] = (time.time() - t1) / n * 1e3
    obs = None
    for a in actions:
        obs, _, _, _ = env.step(np.asarray(a, dtype=np.float64))
    rec["after_actions"] = measure(env, names)
    # What step() returned: LIBERO samples observables on a timer, so these need not be the
    # final sim state (libero-platform.md 6.2).
    keys = ["robot0_eef_pos", "robot0_eef_quat", "robot0_gripper_qpos", "robot0_joint_pos"]
    for n in e.objects_dict.keys():
        keys += [n + "_pos", n + "_quat"]
    rec["obs_after_actions"] = {k: r(obs[k]) for k in keys if obs is not None and k in obs}
    rec["n_actions"] = len(actions)
    if args.xml:
        with open(os.path.join(args.out, f"{suite}__{task}.xml"), "w") as f:
            f.write(e.sim.model.get_xml())
    rec["seconds"] = time.time() - t0
    env.close()
    return rec


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--suite", required=True)
    p.add_argument("--tasks", default="all", help="comma-separated indices into the sorted BDDL list, or all")
    p.add_argument("--rows", default="0")
    p.add_argument("--actions", default=os.path.join(os.path.dirname(__file__), "actions.json"))
    p.add_argument("--out", required=True)
    p.add_argument("--xml", action="store_true", help="also write the compiled MJCF per task")
    p.add_argument("--render", action="store_true", help="also write an agentview PNG")
    p.add_argument("--size", type=int, default=256)
    args = p.parse_args()
    files = task_files(args.suite)
    idx = range(len(files)) if args.tasks == "all" else [int(t) for t in args.tasks.split(",")]
    rows = [int(x) for x in args.rows.split(",")]
    actions = json.load(open(args.actions))
    os.makedirs(args.out, exist_ok=True)
    for i in idx:
        for row in rows:
            task = os.path.basename(files[i])[:-5]
            path = os.path.join(args.out, f"{args.suite}__{task}__row{row}.json")
            if os.path.exists(path) and not args.render:
                continue
            try:
                rec = dump_one(files[i], args.suite, row, actions, args)
            except Exception as exc:
                print(f"FAILED {args.suite} {task} row {row}: {exc!r}", file=sys.stderr)
                continue
            with open(path, "w") as f:
                json.dump(rec, f)
            print(f"{args.suite} {i} {task} row {row}: {rec['seconds']:.1f}s", flush=True)


if __name__ == "__main__":
    main()
