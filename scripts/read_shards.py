#!/usr/bin/python3
"""Reads a `skytopia collect` folder with the Python standard library and numpy (docs/data.md).

    python3 scripts/read_shards.py data/train        # one line per flight, then the totals
    python3 scripts/read_shards.py data/train --sheet indoor-01/r0/0000 flight.png
                                                     # a picture of one flight: every 25th view,
                                                     # its depth, and the subgoal views

Import it to iterate flights in your own loader: `for meta, steps, frames, goals in flights(shard)`.
"""
import io
import json
import struct
import sys
import tarfile
import zlib
from pathlib import Path

import numpy as np


def flights(shard_path):
    """Yields (meta, steps [T,30] float32, frames [T,S,S,3] uint8, goals [G,S,S,3] uint8)."""
    with tarfile.open(shard_path) as tar:
        members = {m.name: m for m in tar.getmembers()}

        def load(name):
            return np.load(io.BytesIO(tar.extractfile(members[name]).read()))

        for name in sorted(members):
            if name.endswith(".json"):
                key = name[: -len(".json")]
                meta = json.loads(tar.extractfile(members[name]).read())
                yield meta, load(key + ".steps.npy"), load(key + ".frames.npy"), load(key + ".goals.npy")


def write_png(path, rgb):
    """An RGB uint8 [H,W,3] array as a PNG, with zlib alone."""
    h, w, _ = rgb.shape
    raw = b"".join(b"\x00" + rgb[y].tobytes() for y in range(h))
    chunk = lambda kind, data: (struct.pack(">I", len(data)) + kind + data +
                                struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))
    Path(path).write_bytes(b"\x89PNG\r\n\x1a\n" +
                           chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)) +
                           chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))


def sheet(folder, key, out, every=25, per_row=12):
    """Rows of every `every`-th view with its depth below it, then the subgoal views."""
    for shard in sorted(Path(folder, "shards").glob("*.tar")):
        for meta, steps, frames, goals in flights(shard):
            if meta["key"] != key:
                continue
            with tarfile.open(shard) as tar:
                depth = np.load(io.BytesIO(tar.extractfile(key + ".depth.npy").read()))

            def grey(d):  # the training target's log scale, near bright: 0 m white, 25.5 m black
                v = 255 * (1 - np.log1p(d / 10) / np.log1p(25.5))
                return np.repeat(v.round().astype(np.uint8)[..., None], 3, -1)

            tiles = [np.concatenate([frames[t], grey(depth[t])], 0) for t in range(0, len(frames), every)]
            tiles += [np.concatenate([g, np.zeros_like(g)], 0) for g in goals]
            while len(tiles) % per_row:
                tiles.append(np.zeros_like(tiles[0]))
            rows = [np.concatenate(tiles[i:i + per_row], 1) for i in range(0, len(tiles), per_row)]
            write_png(out, np.concatenate(rows, 0))
            print(f"{out}: {key}, {len(frames)} steps every {every}, {len(goals)} subgoal views")
            return
    sys.exit(f"{folder}: no flight {key}")


def main(folder):
    manifest = json.loads((Path(folder) / "manifest.json").read_text())
    columns = manifest["columns"]
    label = slice(columns.index("a_vx"), columns.index("a_yaw_rate") + 1)
    rows = 0
    for shard in sorted((Path(folder) / "shards").glob("*.tar")):
        for meta, steps, frames, goals in flights(shard):
            assert steps.shape == (meta["steps"], len(columns)) and frames.shape[0] == meta["steps"]
            print(f"{meta['key']} {meta['termination']} steps {steps.shape[0]} frames "
                  f"{'x'.join(map(str, frames.shape))} goals {goals.shape[0]} "
                  f"mean label {[round(float(v), 3) for v in steps[:, label].mean(axis=0)]}")
            rows += steps.shape[0]
    print(f"{len(manifest['flights'])} flights, {rows} steps")


if __name__ == "__main__":
    if len(sys.argv) == 2:
        main(sys.argv[1])
    elif len(sys.argv) == 5 and sys.argv[2] == "--sheet":
        sheet(sys.argv[1], sys.argv[3], sys.argv[4])
    else:
        sys.exit(__doc__)
