#!/usr/bin/python3
"""Misbehaving clients of the remote protocol (docs/protocol.md), each on its own connection.

Usage: bad_clients.py PORT TOKEN_FILE CASE
Cases print one line "ok ..." when the server reacted as specified, else "FAIL ..." and exit 1.
"""
import socket
import struct
import sys
import time
import zlib


def message(kind, payload=b""):
    head = kind + struct.pack("<I", len(payload)) + payload
    return head + struct.pack("<I", zlib.crc32(head))


def hello(token, version=1):
    series = struct.pack("<I", 0) if version >= 3 else b""  # protocol 3: an empty series UID
    return message(b"HELO", b"IBRACNET" + struct.pack("<II", version, len(token)) + token +
                   struct.pack("<I", 0) + series)


def read_message(s):
    data = b""
    while len(data) < 8:
        chunk = s.recv(8 - len(data))
        if not chunk:
            return None, b""
        data += chunk
    kind, length = data[:4], struct.unpack("<I", data[4:8])[0]
    rest = b""
    while len(rest) < length + 4:
        chunk = s.recv(length + 4 - len(rest))
        if not chunk:
            return kind, None
        rest += chunk
    return kind, rest[:length]


def pose(eye, target, up, fov, w, h):
    return message(b"POSE", struct.pack("<10d2I", *eye, *target, *up, fov, w, h))


def main():
    port, token = int(sys.argv[1]), open(sys.argv[2], "rb").read().strip()
    case = sys.argv[3]
    s = socket.create_connection(("127.0.0.1", port), timeout=20)
    if case == "wrong-version":
        s.sendall(hello(token, version=7))
        kind, payload = read_message(s)
        text = payload[4:].decode() if payload else ""
        ok = kind == b"ERRR" and "7" in text and "1" in text
        print(("ok  " if ok else "FAIL") + f" wrong version: {kind} {text}")
        return 0 if ok else 1
    # A client of an older protocol than the session needs is refused in one line: protocol 1 at
    # a video server, protocol 3 at an error-bounded one (VCOR).
    refusals = {"version-1-at-a-video-server": (1, "protocol 2", "video"),
                "version-3-at-a-bounded-server": (3, "protocol 4", "bounded")}
    if case in refusals:
        version, needed, server = refusals[case]
        s.sendall(hello(token, version=version))
        kind, payload = read_message(s)
        text = payload[4:].decode() if payload else ""
        ok = kind == b"ERRR" and needed in text
        print(("ok  " if ok else "FAIL") + f" protocol-{version} client at a {server} server: {kind} {text}")
        return 0 if ok else 1
    if case == "slow-sender":
        # One byte of HELO every 0.5 s: a message must arrive whole within the server's timeout.
        start = time.time()
        msg = hello(token)
        try:
            for b in msg:
                s.sendall(bytes([b]))
                time.sleep(0.5)
            kind, _ = read_message(s)
        except OSError:
            kind = None
        closed = time.time() - start
        # The whole HELO takes len(msg)*0.5 s; the server must give up long before.
        ok = closed < len(msg) * 0.5 and kind in (None, b"ERRR")
        print(("ok  " if ok else "FAIL") + f" slow sender cut off after {closed:.1f} s")
        return 0 if ok else 1
    # Authenticated cases.
    s.sendall(hello(token))
    kind, payload = read_message(s)
    if kind != b"WLCM":
        print(f"FAIL no welcome: {kind}")
        return 1
    w, h = struct.unpack("<II", payload[8:16]) if len(payload) >= 16 else (0, 0)
    if case == "half-message":
        # Half a POSE, then the connection drops.
        s.sendall(pose((300, 0, 0), (0, 0, 0), (0, 0, 1), 30, w, h)[:40])
        s.close()
        print("ok   half a message then a disconnect")
        return 0
    if case == "disconnect-mid-frame":
        # Ask for a frame and hang up while the server renders and sends it.
        s.sendall(pose((300, 0, 0), (0, 0, 0), (0, 0, 1), 30, w, h))
        s.recv(100)
        s.close()
        print("ok   disconnected in the middle of a frame")
        return 0
    if case == "bad-pose":
        s.sendall(pose((float("nan"), 0, 0), (0, 0, 0), (0, 0, 1), 30, w, h))
        kind, payload = read_message(s)
        ok = kind == b"ERRR"
        print(("ok  " if ok else "FAIL") + f" a NaN pose: {kind} {payload[4:].decode() if payload else ''}")
        return 0 if ok else 1
    print(f"FAIL unknown case {case}")
    return 1


if __name__ == "__main__":
    sys.exit(main())
