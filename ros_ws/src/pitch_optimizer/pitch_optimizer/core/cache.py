"""A small least-recently-used cache keyed by digests of numbers (meshes, weights, motions)."""
from __future__ import annotations

import collections
import hashlib

import numpy as np


def digest(*parts) -> str:
    """SHA-256 of the parts as float64 arrays: equal numbers give equal digests."""
    sha = hashlib.sha256()
    for part in parts:
        array = np.ascontiguousarray(part, dtype=float)
        sha.update(str(array.shape).encode())
        sha.update(array.tobytes())
    return sha.hexdigest()


class LruCache:
    """Keeps the ``capacity`` most recently used values."""

    def __init__(self, capacity: int):
        self.capacity = capacity
        self._entries: collections.OrderedDict = collections.OrderedDict()

    key = staticmethod(digest)

    def __len__(self) -> int:
        return len(self._entries)

    def get(self, key):
        if key in self._entries:
            self._entries.move_to_end(key)
        return self._entries.get(key)

    def put(self, key, value) -> None:
        self._entries[key] = value
        self._entries.move_to_end(key)
        while len(self._entries) > self.capacity:
            self._entries.popitem(last=False)
