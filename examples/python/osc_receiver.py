#!/usr/bin/env python3
"""Receive motif's OSC events (output.osc in the engine config) and react to each segment.

    pip install python-osc
    python examples/python/osc_receiver.py --port 9200

Prints the bound port first, then one line per message. With --until ADDRESS it exits after
the first message to that address and prints every message received as one JSON list (the tests
use this; --port 0 picks a free port). See docs/PROTOCOL.md for the messages.
"""
import argparse
import json
import threading

from pythonosc.dispatcher import Dispatcher
from pythonosc.osc_server import ThreadingOSCUDPServer


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--port", type=int, default=9200)
    parser.add_argument("--until", help="stop after the first message to this address")
    args = parser.parse_args()
    received = []
    done = threading.Event()

    def on_message(address, *values):
        received.append([address, *values])
        if address == "/motif/segment" and not args.until:
            performer, action, style, confidence, start, end = values[:6]
            # The style's familiarity (-1: the model has none); below 0.01 the style is unlike
            # its training clips (a performer the model never saw): trust the action only.
            style_familiarity = values[7] if len(values) > 7 else -1.0
            doubt = " (style unlike its training clips)" if 0 <= style_familiarity < 0.01 else ""
            # React here: trigger a sound, a light, a game event...
            print(f"{performer}: {action} ({style}) frames {start}-{end}{doubt}", flush=True)
        if args.until and address == args.until:
            done.set()

    dispatcher = Dispatcher()
    dispatcher.set_default_handler(on_message)
    server = ThreadingOSCUDPServer(("127.0.0.1", args.port), dispatcher)
    print(server.server_address[1], flush=True)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    if args.until:
        done.wait(120)
        print(json.dumps(received), flush=True)
    else:
        done.wait()


if __name__ == "__main__":
    main()
