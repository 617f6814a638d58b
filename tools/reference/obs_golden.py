"""Extracts the observation-timing golden files from dump.py output.

    python3 tools/reference/obs_golden.py DUMP.json... OUT_DIR

Keeps, per dump, the fixed action sequence, the observation vectors LIBERO's last step()
returned (`obs_after_actions`) and, for contrast, the final simulator state (`after_actions`:
eef pose, gripper, object poses) -- a few kilobytes each.
"""

import json
import os
import sys


def main():
    *dumps, out = sys.argv[1:]
    actions = json.load(open(os.path.join(os.path.dirname(__file__), "actions.json")))
    os.makedirs(out, exist_ok=True)
    for path in dumps:
        d = json.load(open(path))
        a = d["after_actions"]
        rec = {
            "suite": d["suite"],
            "task": d["task"],
            "row": d["row"],
            "actions": actions,
            "libero_obs": d["obs_after_actions"],
            "final_state": {
                "eef_pos": a["eef_pos"],
                "eef_quat_xyzw": a["eef_quat_xyzw"],
                "gripper_qpos": a["gripper_qpos"],
                "objects": a["objects"],
            },
        }
        name = f"{d['suite']}__{d['task']}__row{d['row']}.json"
        with open(os.path.join(out, name), "w") as f:
            json.dump(rec, f, indent=None)
        print(name)


if __name__ == "__main__":
    main()
