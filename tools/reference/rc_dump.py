"""Dump RoboCerebra's LIBERO fork's own numbers for Cerebra's RoboCerebra-scene tests.

Runs inside a reference virtualenv built by setup_venv.sh and turned into the fork by the shared
rc-fork-venv.sh. For each BDDL file (rc_bddl/: one coffee-table, one kitchen, one study task written
in RoboCerebra's style) it builds the environment the way the released evaluator does (the problem
class chosen by the BDDL problem name, OSC_POSE, Panda), calls seed(0), reset(), and records:

  the compiled model's cameras (name, pos, quat, in model order), every region site (world pos,
  size), nq/nv, object and fixture poses after reset;

then replays a scripted list of events -- env steps, teleports of one object (free-joint qpos set,
its velocity zeroed, mj_forward), setting the skip-orientation flag, bare checks -- and after each
event calls _check_success(goal) as episode.py does, recording total, all_done, per-object progress,
the skip flag, the leave-the-table flags, and which tracked regions hold each object. The events
(with absolute teleport poses) are written into the JSON, so a replay needs nothing else.

Usage:
  LIBERO_CONFIG_PATH=<rc config> MUJOCO_GL=egl python rc_dump.py --out DIR [BDDL...]
"""

import argparse
import glob
import json
import math
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))

NOOP = [0, 0, 0, 0, 0, 0, -1]


def r(v):
    return [float(x) for x in np.asarray(v).ravel()]


def qx(deg):
    """Quaternion (wxyz) of a rotation about world x."""
    a = math.radians(deg) / 2
    return [math.cos(a), math.sin(a), 0.0, 0.0]


def qmul(a, b):
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return [
        w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
        w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
        w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
        w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
    ]


# Per scene: (main object, its container region, plate, third object, pourer, table region).
ROLES = {
    "libero_coffee_table_manipulation": (
        "cookies_1", "basket_1_contain_region", "plate_1", "milk_1", "wine_bottle_1",
        "coffee_table_table_region",
    ),
    "libero_kitchen_tabletop_manipulation": (
        "akita_black_bowl_1", "wooden_cabinet_1_top_side", "plate_1", "cookies_1", "wine_bottle_1",
        "kitchen_table_table_region",
    ),
    "libero_study_tabletop_manipulation": (
        "black_book_1", "wooden_two_layer_shelf_1_top_side", "plate_1", "popcorn_1", "wine_bottle_1",
        "study_table_table_region",
    ),
}


def goal_for(problem):
    a, c, p, m, w, table = ROLES[problem]
    return {
        a: [["pick", a], ["in", a, c], ["in", a, table]],
        p: [["in", p, table], ["pick", p]],
        m: [["pick", m]],
        w: [["pick", w], ["pour", w, p]],
    }


def body_pose(e, name):
    import mujoco

    m, d = e.sim.model._model, e.sim.data._data
    bid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, name + "_main")
    return r(d.xpos[bid]), r(d.xquat[bid])


def teleport(e, name, pos, quat):
    import mujoco

    m, d = e.sim.model._model, e.sim.data._data
    jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name + "_joint0")
    qa, va = m.jnt_qposadr[jid], m.jnt_dofadr[jid]
    d.qpos[qa : qa + 3] = pos
    d.qpos[qa + 3 : qa + 7] = quat
    d.qvel[va : va + 6] = 0.0
    mujoco.mj_forward(m, d)


def snapshot(e, goal, res):
    completion, total, all_done = res
    locs = {}
    for obj in e.object_names:
        locs[obj] = [reg for reg in e.regions if e._eval_predicate(["in", obj, reg])]
    return {
        "total": int(total),
        "all_done": bool(all_done),
        "progress": {k: int(e._state_progress[k]) for k in goal},
        "skip_pick_quat_once": bool(getattr(e, "skip_pick_quat_once", False)),
        "has_left_table": {k: bool(e._has_left_table.get(k, False)) for k in goal},
        "regions": locs,
    }


def run(bddl, out):
    from libero.libero.envs.env_wrapper import ControlEnv
    import mujoco

    env = ControlEnv(bddl_file_name=bddl, has_offscreen_renderer=False, use_camera_obs=False)
    env.seed(0)
    env.reset()
    e = env.env
    problem = e.parsed_problem["problem_name"]
    m, d = e.sim.model._model, e.sim.data._data
    cams = []
    for i in range(m.ncam):
        cams.append(
            {
                "name": mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_CAMERA, i),
                "pos": r(m.cam_pos[i]),
                "quat": r(m.cam_quat[i]),
                "world_pos": r(d.cam_xpos[i]),
            }
        )
    sites = {}
    for reg in e.parsed_problem["regions"].keys():
        sid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, reg)
        if sid >= 0:
            sites[reg] = {"world_pos": r(d.site_xpos[sid]), "size": r(m.site_size[sid])}
    names = list(e.objects_dict.keys()) + list(e.fixtures_dict.keys())
    poses = {}
    for n in names:
        p, q = body_pose(e, n)
        poses[n] = {"pos": p, "quat_wxyz": q}
    rec = {
        "bddl": os.path.basename(bddl),
        "problem": problem,
        "nq": int(m.nq),
        "nv": int(m.nv),
        "cameras": cams,
        "sites": sites,
        "tracked_regions": list(e.regions),
        "reset_poses": poses,
        "reset_qpos": r(d.qpos),
        "pour_quat_threshold": float(e.pour_quat_threshold),
    }
    goal = goal_for(problem)
    a, c, p, mm, w, table = ROLES[problem]
    events = []
    checks = []

    def check():
        checks.append(snapshot(e, goal, e._check_success(goal)))

    # 1. the evaluator's wait: no-op steps, a check after each
    for _ in range(10):
        env.step(np.asarray(NOOP, dtype=np.float64))
        events.append({"op": "step", "action": NOOP})
        check()
    a0, aq = body_pose(e, a)
    p0, pq = body_pose(e, p)
    m0, mq = body_pose(e, mm)
    _, wq = body_pose(e, w)
    site = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, c)
    cpos = r(d.site_xpos[site])

    def tp(name, pos, quat):
        teleport(e, name, pos, quat)
        events.append({"op": "teleport", "obj": name, "pos": r(pos), "quat": r(quat)})
        check()

    def flag():
        e.skip_pick_quat_once = True
        events.append({"op": "skip_flag"})
        check()

    up = lambda v, dz: [v[0], v[1], v[2] + dz]
    tilted = list(np.asarray(qx(90.0)))
    # 2. the skip-orientation flag set with no pick to consume it
    flag()
    # 3. lifted and turned: suppressed unless the flag is still set
    tp(a, up(a0, 0.25), tilted)
    # 4. upright again, still lifted: the last regions are already 'None'
    tp(a, up(a0, 0.25), aq)
    # 5. back down, 6. lifted upright: a pick
    tp(a, a0, aq)
    tp(a, up(a0, 0.25), aq)
    # 7. into the container, 8. out of the table, 9. back on the table
    tp(a, cpos, aq)
    tp(a, up(a0, 0.25), aq)
    tp(a, a0, aq)
    # the plate: leaves the table and comes back (the leave-the-table rule), then a pick
    tp(p, up(p0, 0.25), pq)
    tp(p, p0, pq)
    tp(p, up(p0, 0.25), pq)
    tp(p, p0, pq)
    # the third object: lifted
    tp(mm, up(m0, 0.25), mq)
    tp(mm, m0, mq)
    # 10. the pourer lifted next to the plate (a pick), then for a full log as it stood, then turning 0.45 deg per check
    # (17.55 deg over a full log: over 0.1, under 0.2), then 1.5 deg per check
    near = [p0[0], p0[1] + 0.1, p0[2] + 0.15]
    tp(w, near, wq)
    for _ in range(40):
        events.append({"op": "check"})
        check()
    for k in range(45):
        tp(w, near, qmul(qx(0.45 * k), wq))
    for k in range(45):
        tp(w, near, qmul(qx(0.45 * 44 + 1.5 * (k + 1)), wq))
    rec["goal"] = goal
    rec["events"] = events
    rec["checks"] = checks
    env.close()
    path = os.path.join(out, os.path.basename(bddl)[:-5] + ".rc.json")
    with open(path, "w") as f:
        json.dump(rec, f, indent=0)
    print(f"{problem}: {len(events)} events, final total {checks[-1]['total']} -> {path}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", required=True)
    ap.add_argument("bddl", nargs="*")
    args = ap.parse_args()
    files = args.bddl or sorted(glob.glob(os.path.join(HERE, "rc_bddl", "*.bddl")))
    os.makedirs(args.out, exist_ok=True)
    for f in files:
        run(f, args.out)


if __name__ == "__main__":
    sys.exit(main())
