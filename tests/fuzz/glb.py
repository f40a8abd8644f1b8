"""Taking a glTF file apart and putting it back together, for mutations."""

from __future__ import annotations

import json
import struct
from pathlib import Path

JSON, BIN = 0x4E4F534A, 0x004E4942


def read_asset(path: Path) -> tuple[dict, bytes | None]:
    """A .glb's or .gltf's JSON document and GLB binary chunk (None for .gltf)."""
    data = path.read_bytes()
    if data[:4] != b"glTF":
        return json.loads(data), None
    off, doc, blob = 12, None, None
    while off + 8 <= len(data):
        size, kind = struct.unpack("<II", data[off : off + 8])
        chunk = data[off + 8 : off + 8 + size]
        if kind == JSON:
            doc = json.loads(chunk)
        elif kind == BIN and blob is None:
            blob = chunk
        off += 8 + size
    assert doc is not None
    return doc, blob


def glb_bytes(doc: dict | bytes, blob: bytes | None) -> bytes:
    """A GLB container of ``doc`` (or its JSON text) and ``blob`` (NaN and Infinity kept as Python's json writes them)."""
    js = doc if isinstance(doc, bytes) else json.dumps(doc, separators=(",", ":")).encode()
    js += b" " * (-len(js) % 4)
    chunks = struct.pack("<II", len(js), JSON) + js
    if blob is not None:
        blob = blob + b"\0" * (-len(blob) % 4)
        chunks += struct.pack("<II", len(blob), BIN) + blob
    return b"glTF" + struct.pack("<II", 2, 12 + len(chunks)) + chunks


def element_offset(doc: dict, accessor: int) -> int | None:
    """Where accessor's first element starts in the GLB binary chunk (None: not stored there)."""
    a = doc["accessors"][accessor]
    if a.get("bufferView") is None:
        return None
    v = doc["bufferViews"][a["bufferView"]]
    if doc["buffers"][v["buffer"]].get("uri") is not None:
        return None
    return v.get("byteOffset", 0) + a.get("byteOffset", 0)
