"""The demonstration cursor both replay servers share.

A demonstration is a JSON file {"steps": [{"instruction": str, "actions": [[7 floats], ...]}, ...]},
one entry per subgoal of a recorded run (`cerebra` writes it from a scripted-controller episode).
A cursor walks it for one client connection:

* a query whose prompt names a later step jumps to that step (a subgoal switch);
* it answers actions[cursor : cursor + horizon] of the current step (shorter at the step's end,
  so a chunk never spans two steps) and advances by min(replan_steps, len(chunk)), the number of
  actions the client runs open-loop before its next query;
* past the step's end it answers `horizon` hold actions (no motion, the last gripper command).

With --ignore-prompt every step is joined into one stream (the VLA-only baseline sends the whole
task's instruction every time).
"""

import json

import numpy as np


def load(path, ignore_prompt):
    with open(path) as f:
        demo = json.load(f)
    steps = [(s.get("instruction", ""), np.asarray(s["actions"], dtype=np.float64).reshape(-1, 7))
             for s in demo["steps"]]
    if ignore_prompt:
        steps = [("", np.concatenate([a for _, a in steps], axis=0))]
    return steps


class Cursor:
    def __init__(self, steps, horizon, replan_steps, ignore_prompt):
        self.steps = steps
        self.horizon = horizon
        self.replan = replan_steps
        self.ignore_prompt = ignore_prompt
        self.step = 0
        self.at = 0
        self.queries = 0
        self.last_gripper = -1.0

    def next(self, prompt):
        self.queries += 1
        if not self.ignore_prompt:
            later = [i for i in range(self.step + 1, len(self.steps)) if self.steps[i][0] == prompt]
            if self.steps and self.steps[self.step][0] != prompt and later:
                self.step, self.at = later[0], 0
        actions = self.steps[self.step][1] if self.steps else np.zeros((0, 7))
        chunk = actions[self.at:self.at + self.horizon]
        if len(chunk) == 0:
            hold = np.zeros((self.horizon, 7))
            hold[:, 6] = self.last_gripper
            return hold
        self.at += min(self.replan, len(chunk))
        self.last_gripper = float(chunk[min(self.replan, len(chunk)) - 1, 6])
        return chunk


def describe(obs):
    """Keys, shapes and dtypes of an observation, as JSON."""
    out = {}
    for k, v in obs.items():
        if isinstance(v, np.ndarray):
            out[k] = {"type": "ndarray", "dtype": v.dtype.str, "shape": list(v.shape)}
        else:
            out[k] = {"type": type(v).__name__, "value": v if isinstance(v, (str, int, float, bool)) else str(v)}
    return out


def dump(obs, directory, index):
    """Writes the observation of one query: obs-<i>.json (keys, shapes, dtypes) and obs-<i>.npz."""
    import os
    os.makedirs(directory, exist_ok=True)
    with open(os.path.join(directory, f"obs-{index}.json"), "w") as f:
        json.dump(describe(obs), f, indent=1, sort_keys=True)
    arrays = {k.replace("/", "__"): v for k, v in obs.items() if isinstance(v, np.ndarray)}
    np.savez(os.path.join(directory, f"obs-{index}.npz"), **arrays)
