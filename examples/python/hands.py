#!/usr/bin/env python3
"""Print both hands as the Watching Window tracker publishes them on ww/hands.

    pip install eclipse-zenoh==1.10.2
    python3 examples/python/hands.py [--connect tcp/127.0.0.1:7447] [--count N]

Each line: frame, whether every filter tracks, and each palm centre in metres (booth frame, y up).
The payload's fields are documented in docs/tracker.md.
"""

import argparse
import json
import sys

import zenoh


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--connect", default="tcp/127.0.0.1:7447", help="the router's endpoint")
    parser.add_argument("--prefix", default="ww", help="the key prefix (ww unless --prefix was given to ww)")
    parser.add_argument("--count", type=int, default=0, help="stop after this many messages (0: never)")
    args = parser.parse_args()

    conf = zenoh.Config()
    conf.insert_json5("mode", '"client"')
    conf.insert_json5("connect/endpoints", json.dumps([args.connect]))
    conf.insert_json5("scouting/multicast/enabled", "false")
    seen = 0
    with zenoh.open(conf) as session:
        hands = session.declare_subscriber(f"{args.prefix}/hands")
        for sample in hands:
            msg = json.loads(sample.payload.to_string())
            if msg.get("version") != 1:
                print(f"unknown ww/hands version {msg.get('version')}; this example reads version 1", file=sys.stderr)
                return 1
            left, right = msg["left"]["position_m"], msg["right"]["position_m"]
            fmt = lambda p: " ".join(f"{v:+.3f}" for v in p)
            print(f"frame {msg['frame']} tracking {str(msg['tracking']).lower()} left {fmt(left)} right {fmt(right)}", flush=True)
            seen += 1
            if args.count and seen >= args.count:
                return 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
