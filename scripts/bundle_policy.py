#!/usr/bin/env python3
"""Bundles the last round of scripts/recipe.sh as a Skytopia agent (by default the default one).

Usage: scripts/bundle_policy.py --commit REV [--name skytopia] [--runs runs/vision]
                                [--data data/vision] [--round K | --run DIR] [--eval DIR]
                                [--row AGENT] [--probe FILE] [--note TEXT]

Reads RUNS/roundK or DIR (config.json, loss.csv, deployed.pt), the evaluation DIR/table.json
(default RUNS/eval_ood; its rows of AGENT, by default the config's name) and, when given, the
goal-input probe's output, then writes
assets/policy/NAME.pt and its sidecar assets/policy/NAME.json: the commands, the data (from
DATA/manifest.json), the commit and the metrics. NAME is the agent's name in eval and serve; it
must be the run's config name, which the agent reports, unless it is "skytopia" (the default
agent, whose rows take its config's name). REV is the commit of the binary that trained it.
A checkpoint over 20 MB is refused.
"""
import argparse
import collections
import json
import re
import shutil
from pathlib import Path

from bundle_baseline import ROOT, check_commit, deployed_mb, fail, losses, read_json


def data_summary(data: Path):
    """Flights, steps, rounds and endings of a shard folder, from its index."""
    manifest = read_json(data / "manifest.json")
    flights = manifest["flights"]
    if not flights:
        fail(f"{data}/manifest.json: no flights")
    families = collections.Counter(f["scene_id"].split("-")[0] for f in flights)
    return {
        "folder": str(data),
        "flights": len(flights),
        "steps": sum(f["steps"] for f in flights),
        "scenes": len({f["scene_id"] for f in flights}),
        "flights_per_family": dict(families),
        "flights_per_round": dict(collections.Counter(str(f["round"]) for f in flights)),
        "terminations": dict(collections.Counter(f["termination"] for f in flights)),
        "rate_hz": manifest["rate_hz"],
        "image_size": manifest["image_size"],
        "held_out": "every tenth flight, for the validation loss",
    }


def probe_scores(path: Path):
    """The goal-input table of `skytopia probe --goals` output: '| input | score |' rows."""
    scores = {}
    for line in path.read_text().replace("\r", "\n").splitlines():
        m = re.match(r"\| (.+?) \| (-?\d+\.\d+) \|$", line.strip())
        if m:
            scores[m.group(1)] = float(m.group(2))
    if not scores:
        fail(f"{path}: no goal-input rows (the output of skytopia probe --goals)")
    return scores


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--commit", required=True, help="the commit of the binary that trained it")
    p.add_argument("--name", default="skytopia", help="the agent's name: assets/policy/NAME.pt")
    p.add_argument("--runs", type=Path, default=Path("runs/vision"))
    p.add_argument("--data", type=Path, default=Path("data/vision"))
    p.add_argument("--round", type=int, default=0)
    p.add_argument("--run", type=Path, help="the run folder (default RUNS/roundK)")
    p.add_argument("--eval", type=Path, help="the eval folder (default RUNS/eval_ood)")
    p.add_argument("--row", help="the eval table's agent (default the config's name)")
    p.add_argument("--probe", type=Path, help="a file holding `skytopia probe --goals` output")
    p.add_argument("--command", action="append", default=[],
                   help="a command that made it, in order (repeat); default: the recipe's")
    p.add_argument("--note", default="", help="a note on the run or its evaluation")
    a = p.parse_args()

    check_commit(a.commit)
    run = a.run or a.runs / f"round{a.round}"
    evaluation = a.eval or a.runs / "eval_ood"
    config = read_json(run / "config.json")
    if config.get("method", "skytopia") != "skytopia":
        fail(f"{run}: a '{config['method']}' run, not Skytopia (scripts/bundle_baseline.py)")
    if a.name != "skytopia" and a.name != config["name"]:
        fail(f"--name {a.name}: the run's agent calls itself '{config['name']}'")
    deployed = run / "deployed.pt"
    size_mb = deployed_mb(deployed)
    val, seconds, last_step = losses(run)
    table = read_json(evaluation / "table.json")
    row = a.row or config["name"]
    rows = [r for r in table.get("rows", []) if r.get("agent") == row]
    if not rows:
        fail(f"{evaluation}/table.json: no rows of '{row}'")
    sidecar = {
        "name": a.name,
        "description": config.get("description", ""),
        "file": f"assets/policy/{a.name}.pt",
        "kind": f"deployed checkpoint: backbone control pathway and action head ({size_mb:.1f} MB)",
        "config": config,
        "commands": a.command or [f"bash scripts/recipe.sh data encoder train"
                                  f"{' dagger' if a.round else ''} eval",
                                  f"cp {deployed} assets/policy/{a.name}.pt"],
        "data": data_summary(a.data),
        "commit": a.commit,
        "catalogue_version": 2,
        "training": {"round": a.round, "steps": last_step, "batch": config["train"]["batch"],
                     "seconds": round(seconds)},
        "metrics": {
            "validation_losses": val,
            "eval": {
                "folder": str(evaluation),
                "agent": row,
                "modes": {r["mode"]: {"episodes": r["episodes"] // r["seeds"], "seeds": r["seeds"],
                                      "mean": r["mean"], "std_over_seeds": r["std"]}
                          for r in rows},
            },
        },
    }
    if a.probe:
        sidecar["metrics"]["goal_input_probe"] = probe_scores(a.probe)
    if a.note:
        sidecar["note"] = a.note
    assets = ROOT / "assets" / "policy"
    shutil.copyfile(deployed, assets / f"{a.name}.pt")
    (assets / f"{a.name}.json").write_text(json.dumps(sidecar, indent=2, ensure_ascii=False) + "\n")
    print(f"assets/policy/{a.name}.pt ({size_mb:.1f} MB) and {a.name}.json written")


if __name__ == "__main__":
    main()
