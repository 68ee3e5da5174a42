#!/usr/bin/env python3
"""A minimal stimulus-side client for NeuroGlow's neurofeedback (docs/feedback.md).

Receives the JSON lines of a session started with
    neuroglow session ... --roi MASK.nii.gz --feedback udp://127.0.0.1:5005
and prints one line per acquisition. Replace the print with your stimulus program's drawing
(PsychoPy, Presentation, a game engine). Standard library only.

    python3 feedback_client.py udp 5005        # datagrams on 127.0.0.1:5005
    python3 feedback_client.py tcp 5005        # connect to a session's tcp://127.0.0.1:5005
"""
import json
import socket
import sys


def lines_udp(port):
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", port))
        while True:
            data, _ = s.recvfrom(65536)
            yield data.decode()


def lines_tcp(port):
    with socket.create_connection(("127.0.0.1", port)) as s:
        buffered = b""
        while True:
            chunk = s.recv(65536)
            if not chunk:
                return  # the session ended
            buffered += chunk
            while b"\n" in buffered:
                line, buffered = buffered.split(b"\n", 1)
                yield line.decode()


def main():
    kind, port = sys.argv[1], int(sys.argv[2])
    for text in (lines_udp if kind == "udp" else lines_tcp)(port):
        m = json.loads(text)
        held = "censored" in m["flags"] or "missing" in m["flags"] or "unusable" in m["flags"]
        value = m["value"]
        print(f"acquisition {m['index']:4d}  t={m['acquisition_s']:7.2f} s  value={value:+.3f}"
              f"{'  (held: ' + ','.join(m['flags']) + ')' if held else ''}", flush=True)


if __name__ == "__main__":
    main()
