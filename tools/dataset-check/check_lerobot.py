"""Reads a LeRobot v3.0 dataset written by `cerebra dataset lerobot` with pyarrow and pandas, the
way LeRobot's loader reads it, and prints a JSON report; exits 1 when a check fails.

    PY=$(tools/dataset-check/setup_venv.sh); $PY tools/dataset-check/check_lerobot.py DATASET
"""
import json
import os
import subprocess
import sys

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq


def main(root):
    checks = {}
    info = json.load(open(os.path.join(root, "meta", "info.json")))
    checks["codebase_version is v3.0"] = info["codebase_version"] == "v3.0"
    data_path = os.path.join(root, info["data_path"].format(chunk_index=0, file_index=0))
    table = pq.read_table(data_path)
    schema = table.schema
    checks["observation.state is float32[8]"] = schema.field("observation.state").type == pa.list_(pa.float32(), 8)
    checks["action is float32[7]"] = schema.field("action").type == pa.list_(pa.float32(), 7)
    for k in ["timestamp", "frame_index", "episode_index", "index", "task_index", "subtask_index"]:
        checks[f"column {k} present"] = k in schema.names
    df = table.select(["timestamp", "frame_index", "episode_index", "index", "task_index", "subtask_index"]).to_pandas()
    checks["total_frames matches the data"] = len(df) == info["total_frames"]
    checks["index is 0..N-1"] = (df["index"].values == range(len(df))).all()
    checks["timestamp = frame_index / fps"] = bool(((df["timestamp"] - df["frame_index"] / info["fps"]).abs() < 1e-4).all())
    tasks = pd.read_parquet(os.path.join(root, "meta", "tasks.parquet"))
    checks["tasks.parquet indexed by the task string"] = all(isinstance(tasks.iloc[i].name, str) for i in range(len(tasks)))
    checks["total_tasks matches tasks.parquet"] = len(tasks) == info["total_tasks"]
    subtasks = pd.read_parquet(os.path.join(root, "meta", "subtasks.parquet"))
    checks["subtasks.parquet indexed by the instruction"] = all(isinstance(subtasks.iloc[i].name, str) for i in range(len(subtasks)))
    checks["every subtask_index is a subtask"] = bool(df["subtask_index"].between(0, len(subtasks) - 1).all())
    eps = pd.read_parquet(os.path.join(root, "meta", "episodes", "chunk-000", "file-000.parquet"))
    checks["total_episodes matches"] = len(eps) == info["total_episodes"]
    ok_ranges = True
    for _, e in eps.iterrows():
        sel = df[df["episode_index"] == e["episode_index"]]
        ok_ranges &= len(sel) == e["length"] == e["dataset_to_index"] - e["dataset_from_index"]
        ok_ranges &= int(sel["index"].min()) == e["dataset_from_index"]
        ok_ranges &= tasks.iloc[int(sel["task_index"].iloc[0])].name == list(e["tasks"])[0]
    checks["episode rows match their frames and task"] = bool(ok_ranges)
    videos = {}
    for key, feat in info["features"].items():
        if feat["dtype"] != "video":
            continue
        path = os.path.join(root, info["video_path"].format(video_key=key, chunk_index=0, file_index=0))
        out = subprocess.run(["ffprobe", "-v", "error", "-count_frames", "-select_streams", "v:0",
                              "-show_entries", "stream=nb_read_frames,width,height", "-of", "json", path],
                             capture_output=True, text=True)
        st = json.loads(out.stdout)["streams"][0]
        videos[key] = st
        checks[f"{key}: one video frame per data frame"] = int(st["nb_read_frames"]) == len(df)
        last = eps.iloc[-1]
        checks[f"{key}: to_timestamp of the last episode = frames / fps"] = abs(
            last[f"videos/{key}/to_timestamp"] - len(df) / info["fps"]) < 1e-6
    # Statistics: meta/stats.json for every feature, and per episode the stats/<feature>/<stat>
    # columns LeRobot's aggregation reads; vector features recomputed from the frames.
    import numpy as np
    stats = json.load(open(os.path.join(root, "meta", "stats.json")))
    feats = [k for k in info["features"]]
    checks["stats.json covers every feature"] = all(k in stats for k in feats)
    checks["stats.json entries have min/max/mean/std/count"] = all(
        all(s in stats[k] for s in ["min", "max", "mean", "std", "count"]) for k in feats if k in stats)
    checks["episodes carry stats/<feature>/<stat> for every feature"] = all(
        f"stats/{k}/{s}" in eps.columns for k in feats for s in ["min", "max", "mean", "std", "count"])
    frames = table.select(["episode_index", "action", "observation.state"]).to_pandas()
    ok_ep = True
    for _, e in eps.iterrows():
        sel = frames[frames["episode_index"] == e["episode_index"]]
        for k in ["action", "observation.state"]:
            x = np.stack(sel[k].to_numpy()).astype(np.float64)
            ok_ep &= np.allclose(np.asarray(e[f"stats/{k}/mean"], dtype=np.float64), x.mean(0), atol=1e-6)
            ok_ep &= np.allclose(np.asarray(e[f"stats/{k}/std"], dtype=np.float64), x.std(0), atol=1e-6)
            ok_ep &= np.allclose(np.asarray(e[f"stats/{k}/min"], dtype=np.float64), x.min(0))
            ok_ep &= int(np.asarray(e[f"stats/{k}/count"])[0]) == len(x)
    checks["per-episode action and state statistics match their frames"] = bool(ok_ep)
    a = np.stack(frames["action"].to_numpy()).astype(np.float64)
    checks["dataset action statistics match the frames"] = bool(
        np.allclose(np.asarray(stats["action"]["mean"]), a.mean(0), atol=1e-6)
        and np.allclose(np.asarray(stats["action"]["std"]), a.std(0), atol=1e-6))
    for key in videos:
        m = np.asarray(stats[key]["mean"], dtype=np.float64)
        checks[f"{key}: image statistics are per channel, shape (3, 1, 1), in [0, 1]"] = bool(
            m.shape == (3, 1, 1) and (np.asarray(stats[key]["min"]) >= 0).all()
            and (np.asarray(stats[key]["max"]) <= 1).all())
        per = [np.array([np.asarray(c).reshape(-1) for c in e[f"stats/{key}/mean"]]).reshape(3)
               for _, e in eps.iterrows()]
        counts = [int(np.asarray(e[f"stats/{key}/count"])[0]) for _, e in eps.iterrows()]
        pooled = sum(c * p for c, p in zip(counts, per)) / max(1, sum(counts))
        checks[f"{key}: dataset image mean is the episodes' count-weighted mean"] = bool(
            np.allclose(pooled, m.reshape(3), atol=1e-9))
    report = {
        "dataset": root,
        "pyarrow": pa.__version__,
        "pandas": pd.__version__,
        "frames": len(df),
        "episodes": len(eps),
        "tasks": [tasks.iloc[i].name for i in range(len(tasks))],
        "subtasks": len(subtasks),
        "videos": videos,
        "checks": {k: bool(v) for k, v in checks.items()},
        "all_ok": all(bool(v) for v in checks.values()),
    }
    print(json.dumps(report, indent=2))
    return 0 if report["all_ok"] else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
