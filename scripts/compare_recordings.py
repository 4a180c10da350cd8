"""Compare the recorded signals of two runs topic by topic (regression check of a refactoring).

    python3 scripts/compare_recordings.py BEFORE.mcap AFTER.mcap [--prefix /bearing/] [--tolerance 1e-9]

For every block topic under ``--prefix`` that both files hold, prints the largest difference of any
channel relative to that channel's largest magnitude in BEFORE, on the samples both files share (same
times), and exits 1 if one exceeds ``--tolerance`` or the sample times differ.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from mbs_gearbox.record.reader import read_mcap


def relative_differences(before: str, after: str, prefix: str) -> dict[str, float]:
    """Largest channel difference / channel magnitude per topic (inf where the sample times differ)."""
    a = {k: g for k, g in read_mcap(before).items() if k.startswith(prefix) and not k.startswith("/preview")}
    b = {k: g for k, g in read_mcap(after).items() if k.startswith(prefix) and not k.startswith("/preview")}
    out = {}
    for topic in sorted(set(a) & set(b)):
        ga, gb = a[topic], b[topic]
        if ga.time.shape != gb.time.shape or not np.array_equal(ga.time, gb.time):
            out[topic] = float("inf")
            continue
        scale = np.maximum(np.abs(ga.values).max(axis=0), 1e-300)
        out[topic] = float((np.abs(gb.values - ga.values).max(axis=0) / scale).max())
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("before")
    p.add_argument("after")
    p.add_argument("--prefix", default="/bearing/", help="topics to compare (default: the bearing forces)")
    p.add_argument("--tolerance", type=float, default=1e-9, help="largest relative difference allowed")
    args = p.parse_args(argv)
    diffs = relative_differences(args.before, args.after, args.prefix)
    if not diffs:
        print(f"no common topics under {args.prefix!r}")
        return 1
    for topic, d in diffs.items():
        print(f"{topic:40s} {d:.3e}")
    worst = max(diffs.values())
    print(f"largest relative difference {worst:.3e} (tolerance {args.tolerance:g})")
    return 0 if worst <= args.tolerance else 1


if __name__ == "__main__":
    sys.exit(main())
