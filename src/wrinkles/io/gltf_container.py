"""The glTF container: the JSON (``.gltf``, or the GLB's chunks), its buffers (GLB binary chunk,
data URIs, files beside it, kept inside the asset's folder) and accessor decoding (byte strides,
normalised integers, sparse storage). What the accessors mean is :mod:`wrinkles.io.gltf`'s.
"""

from __future__ import annotations

import base64
import json
import os
import re
import struct
import urllib.parse
from pathlib import Path

import numpy as np

from ..errors import WrinklesError
from ..limits import MAX_ACCESSOR_BYTES, MAX_FILE_BYTES, MAX_JSON_DEPTH
from .jsonfile import text_depth

COMPONENT_DTYPES = {5120: np.int8, 5121: np.uint8, 5122: np.int16, 5123: np.uint16, 5125: np.uint32, 5126: np.float32}
TYPE_SIZES = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
GLB_MAGIC = b"glTF"
GLB_JSON, GLB_BIN = 0x4E4F534A, 0x004E4942  # chunk types


def _bad(path: Path, why: str) -> WrinklesError:
    return WrinklesError(f"glTF file {str(path)!r}: {why}")


def _read_document(path: Path) -> tuple[dict, bytes | None]:
    """The file's JSON document, parsed once, and the GLB binary chunk (None for ``.gltf``)."""
    if not path.exists():
        raise _bad(path, "no such file")
    if path.is_dir():
        raise _bad(path, "is a folder")
    size = path.stat().st_size
    if size > MAX_FILE_BYTES:
        raise _bad(path, f"is {size} bytes, over the {MAX_FILE_BYTES} limit (MAX_FILE_BYTES)")
    data = path.read_bytes()
    blob = None
    if data[:4] == GLB_MAGIC:
        text, blob = _glb_chunks(path, data)
    elif path.suffix.lower() == ".glb":
        raise _bad(path, "not a glTF file (a .glb must start with 'glTF')")
    else:
        text = data
    try:
        doc = json.loads(text.decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as e:
        raise _bad(path, f"not a glTF file (not glb and not JSON: {str(e)[:60]})") from None
    except RecursionError:
        raise _bad(path, f"its JSON is nested over {MAX_JSON_DEPTH} levels deep (MAX_JSON_DEPTH)") from None
    if text_depth(text) > MAX_JSON_DEPTH:
        raise _bad(path, f"its JSON is nested over {MAX_JSON_DEPTH} levels deep (MAX_JSON_DEPTH)")
    if not isinstance(doc, dict) or "asset" not in doc:
        raise _bad(path, "not a glTF file (JSON without an 'asset' object)")
    version = str(doc["asset"].get("version", "")) if isinstance(doc["asset"], dict) else ""
    if not version.startswith("2"):
        raise _bad(path, f"glTF version {version or '?'}; only glTF 2.0 is supported")
    return doc, blob


def _glb_chunks(path: Path, data: bytes) -> tuple[bytes, bytes | None]:
    """The JSON and BIN chunks of a GLB container (glTF 2.0 spec, section 4.4)."""
    if len(data) < 12:
        raise _bad(path, "truncated glb (no complete header)")
    version, length = struct.unpack("<II", data[4:12])
    if version != 2:
        raise _bad(path, f"glb version {version}; only glTF 2.0 is supported")
    if length > len(data):
        raise _bad(path, f"truncated glb: the header says {length} bytes, the file has {len(data)}")
    chunks, off = [], 12
    while off + 8 <= length:
        size, kind = struct.unpack("<II", data[off : off + 8])
        if off + 8 + size > length:
            raise _bad(path, f"truncated glb: a chunk of {size} bytes runs past the end")
        chunks.append((kind, data[off + 8 : off + 8 + size]))
        off += 8 + size
    if not chunks or chunks[0][0] != GLB_JSON:
        raise _bad(path, "glb without a JSON chunk first")
    blob = next((c for k, c in chunks[1:] if k == GLB_BIN), None)
    return chunks[0][1], blob


URI_SCHEME = re.compile(r"^[A-Za-z][A-Za-z0-9+.-]*:")


class _Reader:
    """Bytes of buffers, buffer views and accessors, read once and checked against their sizes.

    External files are read only inside the asset's folder (after ``..``, percent-decoding and
    symlinks are resolved) unless ``allow_outside_uris``; data URIs always.
    """

    def __init__(self, gltf, path: Path, blob: bytes | None, allow_outside_uris: bool = False):
        self.g, self.path, self.blob = gltf, path, blob
        self.allow_outside = allow_outside_uris
        self._buffers: dict[int, bytes] = {}

    def uri_file(self, uri: str, what: str) -> Path:
        """The file an external uri names, refused (without opening it) outside the asset's folder."""
        hint = " (pass --allow-outside-uris for an asset you trust)"
        if URI_SCHEME.match(uri) and not uri.lower().startswith("file:"):
            raise _bad(
                self.path,
                f"{what}: uri {uri[:60]!r} is not a file in the asset's folder; only relative paths and data: URIs are read",
            )
        rel = urllib.parse.unquote(uri[5:] if uri.lower().startswith("file:") else uri)
        if "\x00" in rel:
            raise _bad(self.path, f"{what}: uri {uri[:60]!r} holds a NUL character")
        folder = self.path.parent.resolve()
        file = (folder / rel).resolve()
        outside = uri.lower().startswith("file:") or os.path.isabs(rel) or not file.is_relative_to(folder)
        if outside and not self.allow_outside:
            raise _bad(self.path, f"{what}: uri {uri[:60]!r} points outside the asset's folder{hint}")
        if not file.is_file():
            raise _bad(self.path, f"{what} {uri[:60]!r} is missing (looked for {str(file)!r})")
        return file

    def _uri_bytes(self, uri: str, what: str, need: int | None = None) -> tuple[bytes, str]:
        """The bytes a uri holds (at most ``need`` of them) and where they came from."""
        if uri.startswith("data:"):
            if len(uri) > MAX_FILE_BYTES * 4 // 3 + 1024:
                raise _bad(self.path, f"{what}: data URI over the {MAX_FILE_BYTES} byte limit (MAX_FILE_BYTES)")
            try:
                header, payload = uri.split(",", 1)
            except ValueError:
                raise _bad(self.path, f"{what}: malformed data URI") from None
            if ";base64" in header:
                try:
                    return base64.b64decode(payload), "embedded"
                except ValueError:
                    raise _bad(self.path, f"{what}: bad base64 in data URI") from None
            return urllib.parse.unquote_to_bytes(payload), "embedded"
        file = self.uri_file(uri, what)
        size = file.stat().st_size
        if need is None and size > MAX_FILE_BYTES:
            raise _bad(
                self.path, f"{what} {uri[:60]!r} is {size} bytes, over the {MAX_FILE_BYTES} limit (MAX_FILE_BYTES)"
            )
        with open(file, "rb") as f:
            return f.read(need if need is not None else size), str(file)

    def check_buffers(self) -> None:
        """Every external buffer, used or not: in the asset's folder, present, and within
        ``MAX_FILE_BYTES`` (its file and its byteLength), before anything is read."""
        for i, b in enumerate(self.g.buffers):
            if (b.byteLength or 0) > MAX_FILE_BYTES:
                raise _bad(
                    self.path, f"buffer {i} is {b.byteLength} bytes, over the {MAX_FILE_BYTES} limit (MAX_FILE_BYTES)"
                )
            if b.uri is None or b.uri.startswith("data:"):
                continue
            size = self.uri_file(b.uri, f"buffer {i}").stat().st_size
            if size > MAX_FILE_BYTES:
                raise _bad(
                    self.path,
                    f"buffer {i} {b.uri[:60]!r} is {size} bytes, over the {MAX_FILE_BYTES} limit (MAX_FILE_BYTES)",
                )

    def buffer(self, i: int) -> bytes:
        """Buffer ``i``'s bytes (the GLB binary chunk, a data URI or a file), checked against its byteLength."""
        if i not in self._buffers:
            b = self.g.buffers[i]
            if b.uri is None:
                if self.blob is None:
                    raise _bad(self.path, f"buffer {i} has no uri and the file has no binary chunk")
                data = self.blob
            else:
                data, _ = self._uri_bytes(b.uri, f"buffer {i}", need=b.byteLength or 0)
            if len(data) < (b.byteLength or 0):
                raise _bad(self.path, f"buffer {i} holds {len(data)} bytes, expected {b.byteLength} (truncated?)")
            self._buffers[i] = data
        return self._buffers[i]

    def view_bytes(self, view_index: int) -> tuple[bytes, int, int, int | None]:
        """A buffer view's buffer, offset, length and stride, the view checked to fit its buffer."""
        v = self.g.bufferViews[view_index]
        data = self.buffer(v.buffer)
        off = v.byteOffset or 0
        if off + v.byteLength > len(data):
            raise _bad(self.path, f"bufferView {view_index} runs past the end of buffer {v.buffer} (truncated?)")
        return data, off, v.byteLength, v.byteStride

    def _raw(self, view_index: int, offset: int, count: int, dtype, ncomp: int) -> np.ndarray:
        data, voff, vlen, stride = self.view_bytes(view_index)
        itemsize = np.dtype(dtype).itemsize * ncomp
        if stride is not None and stride < itemsize:
            raise _bad(
                self.path,
                f"bufferView {view_index}: byteStride {stride} is smaller than its elements ({itemsize} bytes)",
            )
        stride = stride or itemsize
        start = voff + offset
        need = stride * (count - 1) + itemsize if count else 0
        if offset + need > vlen:
            raise _bad(self.path, f"an accessor runs past the end of bufferView {view_index}")
        if count == 0:
            return np.zeros((0, ncomp), dtype)
        if stride == itemsize:
            return np.frombuffer(data, dtype=dtype, count=count * ncomp, offset=start).reshape(count, ncomp).copy()
        rows = np.lib.stride_tricks.as_strided(
            np.frombuffer(data, dtype=np.uint8, count=need, offset=start),
            shape=(count, itemsize),
            strides=(stride, 1),
        )
        return np.ascontiguousarray(rows).view(dtype).reshape(count, ncomp).copy()

    def accessor(self, index: int, *, as_float: bool = True) -> np.ndarray:
        """An accessor's elements, ``(count, components)``; normalised integers become floats."""
        a = self.g.accessors[index]
        dtype = COMPONENT_DTYPES.get(a.componentType)
        if dtype is None or a.type not in TYPE_SIZES:
            raise _bad(self.path, f"accessor {index} has an unknown component type or type")
        n = TYPE_SIZES[a.type]
        size = a.count * n * np.dtype(dtype).itemsize
        if size > MAX_ACCESSOR_BYTES:
            raise _bad(
                self.path,
                f"accessor {index} holds {size} bytes, over the {MAX_ACCESSOR_BYTES} limit (MAX_ACCESSOR_BYTES)",
            )
        if a.sparse is not None and a.sparse.count > a.count:
            raise _bad(self.path, f"accessor {index}: {a.sparse.count} sparse values for {a.count} elements")
        if a.bufferView is not None:
            out = self._raw(a.bufferView, a.byteOffset or 0, a.count, dtype, n)
        else:
            out = np.zeros((a.count, n), dtype)
        if a.sparse is not None and a.sparse.count:
            sp = a.sparse
            idt = COMPONENT_DTYPES[sp.indices.componentType]  # validated: an index type
            idx = self._raw(sp.indices.bufferView, sp.indices.byteOffset or 0, sp.count, idt, 1)[:, 0].astype(np.int64)
            vals = self._raw(sp.values.bufferView, sp.values.byteOffset or 0, sp.count, dtype, n)
            if idx.size and (idx.max() >= a.count or idx.min() < 0):
                raise _bad(self.path, f"accessor {index}: sparse index out of range")
            out = out.copy()
            out[idx] = vals
        if a.normalized and as_float and dtype != np.float32:
            out = _normalised(out)
        return out


class _Obj:
    """Attribute access over a validated glTF JSON object: ``obj.member``, None when absent.

    Nested objects and lists are wrapped on first access and kept, so looking up ``g.accessors[i]``
    again costs nothing.
    """

    __slots__ = ("_cache", "_d")

    def __init__(self, d: dict):
        self._d: dict = d
        self._cache: dict = {}

    def __getattr__(self, name: str):
        cache = self._cache
        if name not in cache:
            cache[name] = _wrap(self._d.get(name))
        return cache[name]


def _wrap(v):
    if isinstance(v, dict):
        return _Obj(v)
    if isinstance(v, list) and v and isinstance(v[0], (dict, list)):
        return [_wrap(x) for x in v]
    return v


def _normalised(a: np.ndarray) -> np.ndarray:
    """glTF normalised integers to floats (spec 3.11): unsigned c / max, signed max(c / max, -1)."""
    info = np.iinfo(a.dtype)
    f = a.astype(np.float32) / np.float32(info.max)
    return np.maximum(f, -1.0) if info.min < 0 else f
