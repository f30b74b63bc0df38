#!/usr/bin/env python3
"""Makes the test fixtures of this folder from the real 3DGS files they came from (README.md).

Usage: tests/data/reduce.py SOURCE.ply|SOURCE.splat --every K --out DIR

Keeps every K-th Gaussian, so the subset spans the capture as the whole did, and writes it in the
source's own layout: a binary PLY keeps its header with the vertex count changed, a .splat file
keeps its 32-byte records. The output is named like the input, with the new count.
"""
import argparse
import re
import sys
from pathlib import Path


def reduce_ply(data: bytes, every: int):
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode("ascii")
    if "format binary_little_endian" not in header:
        sys.exit("reduce.py: only binary little-endian PLY files are reduced")
    count = int(re.search(r"element vertex (\d+)", header).group(1))
    stride = 4 * header.count("property float")
    if len(data) - end != count * stride:
        sys.exit("reduce.py: the PLY body is not vertex floats only")
    rows = [data[end + i * stride:end + (i + 1) * stride] for i in range(0, count, every)]
    header = header.replace(f"element vertex {count}", f"element vertex {len(rows)}")
    return header.encode("ascii") + b"".join(rows), len(rows)


def reduce_splat(data: bytes, every: int):
    if len(data) % 32:
        sys.exit("reduce.py: a .splat file is 32-byte records")
    rows = [data[i:i + 32] for i in range(0, len(data), 32 * every)]
    return b"".join(rows), len(rows)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("source", type=Path)
    p.add_argument("--every", type=int, required=True)
    p.add_argument("--out", type=Path, required=True)
    a = p.parse_args()
    data = a.source.read_bytes()
    reduce = reduce_ply if a.source.suffix == ".ply" else reduce_splat
    body, count = reduce(data, a.every)
    name = re.sub(r"\d+$", str(count), a.source.stem) + a.source.suffix
    (a.out / name).write_bytes(body)
    print(a.out / name, count)


if __name__ == "__main__":
    main()
