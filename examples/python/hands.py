#!/usr/bin/env python3
"""Print both hands as the Watching Window tracker publishes them on ww/hands.

    pip install eclipse-zenoh==1.10.2
    python3 examples/python/hands.py [--connect tcp/127.0.0.1:7447] [--count N]
    # through the secure router (docs/security.md): log in as the app user, TLS optional
    WW_PASSWORD=... python3 examples/python/hands.py --connect tls/SERVER:7447 --user app --tls-ca certs/ca.pem

Each line: frame, whether every filter tracks, and each palm centre in metres (booth frame, y up).
The payload's fields are documented in docs/tracker.md.
"""

import argparse
import json
import os
import sys

import zenoh


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--connect", default="tcp/127.0.0.1:7447", help="the router's endpoint")
    parser.add_argument("--prefix", default="ww", help="the key prefix (ww unless --prefix was given to ww)")
    parser.add_argument("--count", type=int, default=0, help="stop after this many messages (0: never)")
    parser.add_argument("--user", help="log in as this user (a router with logins: docs/security.md)")
    parser.add_argument(
        "--password",
        default=os.environ.get("WW_PASSWORD"),
        help="the user's password (default: the WW_PASSWORD environment variable)",
    )
    parser.add_argument("--tls-ca", help="PEM file of the CA that signed the router's certificate (tls/ endpoints)")
    args = parser.parse_args()
    if args.user and not args.password:
        print("--user needs a password: --password or WW_PASSWORD", file=sys.stderr)
        return 2

    conf = zenoh.Config()
    conf.insert_json5("mode", '"client"')
    conf.insert_json5("connect/endpoints", json.dumps([args.connect]))
    conf.insert_json5("scouting/multicast/enabled", "false")
    if args.user:
        conf.insert_json5("transport/auth/usrpwd/user", json.dumps(args.user))
        conf.insert_json5("transport/auth/usrpwd/password", json.dumps(args.password))
    if args.tls_ca:
        if not os.path.isfile(args.tls_ca):
            print(f"--tls-ca {args.tls_ca}: no such file", file=sys.stderr)
            return 2
        conf.insert_json5("transport/link/tls/root_ca_certificate", json.dumps(args.tls_ca))
    try:
        session = zenoh.open(conf)
    except zenoh.ZError as e:
        hint = "check --user and --password" if args.user else "is the router running? does it want --user?"
        print(f"cannot reach the router at {args.connect}: {e} ({hint})", file=sys.stderr)
        return 2
    seen = 0
    with session:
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
