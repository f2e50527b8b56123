"""``python -m schemas.reader FILE [--path auto|fast|token]``: print the document md5lint reads, as JSON."""
from __future__ import annotations

import argparse
import sys

from schemas.reader import kind_of, read


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m schemas.reader", description=__doc__)
    p.add_argument("file")
    p.add_argument("--path", choices=("auto", "fast", "token"), default="auto")
    args = p.parse_args(argv)
    with open(args.file, "rb") as fh:
        data = fh.read()
    sys.stdout.write(read(data, kind_of(args.file, data[:65536]), path=args.path).dump() + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
