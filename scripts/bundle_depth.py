#!/usr/bin/env python3
"""Bundles the depth net of scripts/mono_depth.sh as the default of the agent reactive-mono.

Usage: scripts/bundle_depth.py --commit REV [--runs runs/depth] [--data data/vision]
                               [--command CMD ...] [--note TEXT]

Reads RUNS/depth.pt, the last "depth net:" line of RUNS/depth.log (train-depth's output), the
depth-rule table of RUNS/probe.txt and the evaluation tables RUNS/eval_monoTAG/table/table.json
and RUNS/eval_gfTAG/table/table.json of every TAG, then writes assets/depth/reactive-mono.pt
and its sidecar assets/depth/reactive-mono.json: the commands, the data (from DATA/manifest.json), the commit and
the metrics. REV is the commit of the binary that trained it. A file over 20 MB is refused.
"""
import argparse
import json
import re
import shutil
from pathlib import Path

from bundle_baseline import ROOT, check_commit, deployed_mb, fail, read_json
from bundle_policy import data_summary

TRAINED = re.compile(r"depth net: (\d+) steps on (\d+) flights; training loss ([\d.]+); on (\d+) "
                     r"flights of (\d+) held-out scenes ([\d.]+) \(the per-pixel mean depth: ([\d.]+)\)")


def training(log: Path):
    if not log.is_file():
        fail(f"{log}: not found (the output of skytopia train-depth)")
    found = TRAINED.findall(log.read_text().replace("\r", "\n"))
    if not found:
        fail(f"{log}: no 'depth net:' line (the output of skytopia train-depth)")
    steps, flights, train, val_flights, scenes, val, prior = found[-1]
    return {"steps": int(steps), "train_flights": int(flights), "training_loss": float(train),
            "held_out_flights": int(val_flights), "held_out_scenes": int(scenes),
            "held_out_loss": float(val), "per_pixel_mean_loss": float(prior)}


def rule_scores(path: Path):
    """The rows of `skytopia probe --depth-rule`: '| depth | with the goal | goal-free |'."""
    rows = {}
    for line in path.read_text().splitlines():
        m = re.match(r"\| (.+?) \| (-?\d+\.\d+) \| (-?\d+\.\d+) \|$", line.strip())
        if m:
            rows[m.group(1)] = {"with_goal": float(m.group(2)), "goal_free": float(m.group(3))}
    if not rows:
        fail(f"{path}: no depth-rule rows (the output of skytopia probe --depth-rule)")
    return rows


def table(folder: Path, agent: str):
    rows = [r for r in read_json(folder / "table.json").get("rows", []) if r.get("agent") == agent]
    if not rows:
        fail(f"{folder}/table.json: no rows of '{agent}'")
    return {r["mode"]: {"episodes": r["episodes"], "mean": r["mean"]} for r in rows}


def evaluations(runs: Path):
    """Every RUNS/eval_mono*/table beside its RUNS/eval_gf*/table, by folder."""
    out = {}
    for mono in sorted(runs.glob("eval_mono*")):
        if not mono.is_dir():
            continue
        gf = runs / mono.name.replace("eval_mono", "eval_gf")
        out[mono.name] = {"reactive-mono": table(mono / "table", "reactive-mono"),
                          "goal-follower": table(gf / "table", "goal-follower")}
    if not out:
        fail(f"{runs}: no eval_mono* folder (scripts/mono_depth.sh eval)")
    return out


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--commit", required=True, help="the commit of the binary that trained it")
    p.add_argument("--runs", type=Path, default=Path("runs/depth"))
    p.add_argument("--data", type=Path, default=Path("data/vision"))
    p.add_argument("--command", action="append", default=[],
                   help="a command that made it, in order (repeat); default: the script's")
    p.add_argument("--note", default="", help="a note on the run or its evaluation")
    a = p.parse_args()

    check_commit(a.commit)
    net = a.runs / "depth.pt"
    size_mb = deployed_mb(net)
    sidecar = {
        "name": "reactive-mono",
        "description": "the monocular depth network that the agent reactive-mono flies the "
                       "reactive rule by (policy/depth_net.h)",
        "file": "assets/depth/reactive-mono.pt",
        "kind": f"depth-net file, skytopia-depth-net-1 ({size_mb:.1f} MB)",
        "commands": a.command or ["bash scripts/mono_depth.sh data depth probe eval",
                                  "bash scripts/mono_depth.sh bundle"],
        "data": {**data_summary(a.data),
                 "held_out": "every fifth train scene, for the validation loss and the probe"},
        "commit": a.commit,
        "catalogue_version": 2,
        "training": training(a.runs / "depth.log"),
        "metrics": {
            "depth_rule_probe": rule_scores(a.runs / "probe.txt"),
            "eval": evaluations(a.runs),
        },
    }
    if a.note:
        sidecar["note"] = a.note
    assets = ROOT / "assets" / "depth"
    assets.mkdir(exist_ok=True)
    shutil.copyfile(net, assets / "reactive-mono.pt")
    (assets / "reactive-mono.json").write_text(
        json.dumps(sidecar, indent=2, ensure_ascii=False) + "\n")
    print(f"assets/depth/reactive-mono.pt ({size_mb:.1f} MB) and reactive-mono.json written")


if __name__ == "__main__":
    main()
