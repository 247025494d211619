#!/usr/bin/env python3
"""Subscribe to motif's WebSocket events and react to each segment.

    pip install websockets
    python examples/python/ws_subscriber.py ws://127.0.0.1:9101/events?types=segment,onset

Prints "connected" once subscribed, then one line per event. With --until EVENT it exits after
the first event of that type and prints every message received as one JSON list (the tests use
this). See docs/PROTOCOL.md for the messages.
"""
import argparse
import json

from websockets.sync.client import connect


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("url", nargs="?", default="ws://127.0.0.1:9101/events")
    parser.add_argument("--until", help="stop after the first event of this type")
    args = parser.parse_args()
    received = []
    with connect(args.url) as ws:
        print("connected", flush=True)
        while True:
            event = json.loads(ws.recv(timeout=120))
            received.append(event)
            if event["event"] == "segment" and not args.until:
                # React here: trigger a sound, a light, a game event...
                print(f'{event["performer"]}: {event["action"]} ({event["style"]}) '
                      f'frames {event["start_frame"]}-{event["end_frame"]}', flush=True)
            if args.until and event["event"] == args.until:
                break
    if args.until:
        print(json.dumps(received), flush=True)


if __name__ == "__main__":
    main()
