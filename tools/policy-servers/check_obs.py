"""Compares the observation a replay server received with what openpi's LIBERO example would
send for the same scene, built here from the raw LIBERO observation with openpi-client's own
image_tools.

    $(setup_venv.sh openpi) check_obs.py RAW_DIR DUMP_DIR

RAW_DIR holds the raw observation the client saw: agentview_image.npy and
robot0_eye_in_hand_image.npy (uint8 HxWx3 as LIBERO returns them, bottom row first), and
vectors.json (robot0_eef_pos, robot0_eef_quat (xyzw), robot0_gripper_qpos, prompt). DUMP_DIR holds
the server's obs-0.json and obs-0.npz. The example's preprocessing: img[::-1, ::-1], then
image_tools.convert_to_uint8(image_tools.resize_with_pad(img, 224, 224)); the state is
eef_pos ++ axis-angle(eef_quat) ++ gripper_qpos (robosuite's quat2axisangle). Prints a JSON report;
exits 1 on any mismatch.
"""

import json
import math
import os
import sys

import numpy as np
from openpi_client import image_tools


def axis_angle(q):
    x, y, z, w = q
    w = min(max(w, -1.0), 1.0)
    den = math.sqrt(1.0 - w * w)
    if math.isclose(den, 0.0):
        return np.zeros(3)
    return np.array([x, y, z]) * 2.0 * math.acos(w) / den


def main():
    raw_dir, dump_dir = sys.argv[1], sys.argv[2]
    with open(os.path.join(raw_dir, "vectors.json")) as f:
        vec = json.load(f)
    expected = {}
    for key, cam in (("observation/image", "agentview_image"),
                     ("observation/wrist_image", "robot0_eye_in_hand_image")):
        img = np.load(os.path.join(raw_dir, cam + ".npy"))
        img = np.ascontiguousarray(img[::-1, ::-1])
        expected[key] = image_tools.convert_to_uint8(image_tools.resize_with_pad(img, 224, 224))
    expected["observation/state"] = np.concatenate(
        (np.asarray(vec["robot0_eef_pos"]), axis_angle(vec["robot0_eef_quat"]),
         np.asarray(vec["robot0_gripper_qpos"])))
    got = np.load(os.path.join(dump_dir, "obs-0.npz"))
    with open(os.path.join(dump_dir, "obs-0.json")) as f:
        described = json.load(f)
    report = {"received": described, "compared": {}}
    ok = set(described) == {"observation/image", "observation/wrist_image", "observation/state", "prompt"}
    ok = ok and described["prompt"]["value"] == vec["prompt"]
    for key, want in expected.items():
        have = got[key.replace("/", "__")]
        same_meta = have.dtype == want.dtype and have.shape == want.shape
        diff = float(np.abs(have.astype(np.float64) - want.astype(np.float64)).max()) if same_meta else None
        entry = {"dtype": have.dtype.str, "shape": list(have.shape),
                 "expected_dtype": want.dtype.str, "expected_shape": list(want.shape),
                 "max_abs_diff": diff}
        if key != "observation/state":
            # Orientation: the received image is closer to the rotated raw frame than to the raw one.
            raw = np.load(os.path.join(raw_dir, ("agentview_image" if key == "observation/image"
                                                 else "robot0_eye_in_hand_image") + ".npy"))
            unrotated = image_tools.resize_with_pad(np.ascontiguousarray(raw), 224, 224)
            entry["mean_abs_diff_if_not_rotated"] = float(
                np.abs(have.astype(np.float64) - unrotated.astype(np.float64)).mean())
            entry["mean_abs_diff"] = float(np.abs(have.astype(np.float64) - want.astype(np.float64)).mean())
        report["compared"][key] = entry
        tol = 1e-12 if key == "observation/state" else 0.0
        ok = ok and same_meta and diff is not None and diff <= tol
    report["ok"] = bool(ok)
    print(json.dumps(report, indent=1, sort_keys=True))
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
