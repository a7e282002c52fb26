"""Message framing to and from the sandbox worker: one gathered write per message, and what a
partial write leaves (arrays larger than the socket buffer) still arrives whole and in order."""

from __future__ import annotations

import socket
import threading

import numpy as np

from core.systems._worker import recv_message, send_message


def test_messages_with_large_and_empty_arrays_arrive_whole():
    a, b = socket.socketpair()
    rng = np.random.default_rng(0)
    arrays = (rng.random((700_000, 3)), np.empty((0, 4)), rng.random((1, 5)))  # 16.8 MB first
    got = []
    reader = threading.Thread(target=lambda: got.extend(recv_message(b, 1 << 26) for _ in range(2)))
    reader.start()
    try:
        send_message(a, {"op": "run", "n": 3}, arrays)
        send_message(a, {"op": "ping"})
    finally:
        reader.join(timeout=30)
        a.close()
        b.close()
    assert not reader.is_alive() and len(got) == 2
    (head, received), (ping, none) = got
    assert head["op"] == "run" and head["n"] == 3 and ping["op"] == "ping" and none == []
    assert [r.shape for r in received] == [(700_000, 3), (0, 4), (1, 5)]
    for sent, r in zip(arrays, received, strict=True):
        np.testing.assert_array_equal(sent, r)
