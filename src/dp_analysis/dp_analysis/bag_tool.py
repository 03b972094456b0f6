"""``dp-bag recover BAG``: make a killed recording readable again.

``recover`` rebuilds, in place, the MCAP summary and footer and the rosbag2
``metadata.yaml`` of a bag whose recorder was killed (SIGKILL, power, OOM):
every complete chunk is kept, the incomplete tail (at most the recorder's
open chunk, 0.5 s of log time) is cut off.  rosbags, the mcap seeking reader
and ``dp-analyze`` then read it.  Exit status 0, or 2 with one line.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence

from dp_interfaces.bagfile import BagFileError, recover

__all__ = ["main"]

PROG = "dp-bag"


def main(argv: Sequence[str] | None = None) -> int:
    """Command-line entry point (console script ``dp-bag``); returns the exit status."""
    p = argparse.ArgumentParser(prog=PROG, description="rosbag2 MCAP bag tools.")
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("recover", help="rebuild the summary and metadata.yaml of a killed recording")
    r.add_argument("bag", help="bag directory (or its .mcap file)")
    args = p.parse_args(argv)
    t0 = time.perf_counter()
    try:
        res = recover(args.bag)
    except BagFileError as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"{PROG}: error: {args.bag}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    dt = time.perf_counter() - t0
    if res.already_complete:
        print(f"{res.path}: already complete ({res.messages} messages); metadata.yaml rewritten ({dt:.2f} s)")
    else:
        print(
            f"{res.path}: recovered {res.messages} messages in {res.chunks} chunks, "
            f"{res.bytes_dropped} bytes of incomplete tail dropped ({dt:.2f} s)"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
