"""Turns a rollout record of `cerebra eval --backend physical --rollouts DIR` (one JSONL file per
episode) into a demonstration for the replay servers: one step per run of consecutive control
steps with the same subgoal, with the actions applied (rounded to 1e-5 in the record).

    python3 demo_from_rollout.py DIR/<task>/trial0-seed<s>.jsonl > demo.json

Only the standard library is needed. Subgoal labels of the scripted controller are skill names,
not the instructions a learned policy is sent, so serve the result with --ignore-prompt.
"""

import json
import sys


def main():
    steps = []
    with open(sys.argv[1]) as f:
        for line in f:
            rec = json.loads(line)
            if rec.get("type") != "step":
                continue
            if not steps or steps[-1]["instruction"] != rec["subgoal"]:
                steps.append({"instruction": rec["subgoal"], "actions": []})
            steps[-1]["actions"].append(rec["action"])
    json.dump({"steps": steps}, sys.stdout)
    print(f"{len(steps)} steps, {sum(len(s['actions']) for s in steps)} actions", file=sys.stderr)


if __name__ == "__main__":
    main()
