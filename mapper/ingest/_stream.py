"""One linear, damage-tolerant pass over the data section of an MCAP file.

Why not mcap.reader: its seeking reader needs the footer and summary (a truncated log has neither) and its
non-seeking reader raises mid-iteration without telling where. This scan walks the top-level records in file
order, one record (at most one chunk) in memory at a time, and stops cleanly at the first damage, remembering the
byte offset of the damaged record. Messages are handed out as memoryviews into the decompressed chunk, so
messages nobody asked for are never copied.
"""
from __future__ import annotations

import io
import os
import struct
import zlib
from dataclasses import dataclass
from typing import Callable, Iterator

from mcap.data_stream import ReadDataStream
from mcap.records import Channel, Schema

from ._errors import LogNotFoundError, NotMcapError

MAGIC = b"\x89MCAP0\r\n"

_HEADER, _FOOTER, _SCHEMA, _CHANNEL, _MESSAGE, _CHUNK = 0x01, 0x02, 0x03, 0x04, 0x05, 0x06
_DATA_END = 0x0F
_RECORD_HEAD = struct.Struct("<BQ")
_MESSAGE_HEAD = struct.Struct("<HIQQ")      # channel_id, sequence, log_time, publish_time
_CHUNK_HEAD = struct.Struct("<QQQI")        # message_start_time, message_end_time, uncompressed_size, crc


@dataclass(frozen=True)
class Damage:
    """Where a log stops being readable: byte offset of the damaged top-level record and what is wrong."""

    offset: int
    detail: str


@dataclass(frozen=True)
class RawMessage:
    channel: Channel
    schema: Schema | None
    log_time: int
    data: memoryview


class _RecordError(Exception):
    pass


def check_magic(path) -> None:
    """Raise LogNotFoundError / NotMcapError unless `path` is a file that starts with the MCAP magic."""
    if not os.path.isfile(path):
        raise LogNotFoundError(path)
    with open(path, "rb") as f:
        head = f.read(len(MAGIC))
    if not head:
        raise NotMcapError(path, "the file is empty")
    if head != MAGIC:
        raise NotMcapError(path, f"it does not start with the MCAP magic (first bytes {head[:8]!r})")


class McapScan:
    """Iterate the messages of an MCAP file in file order; afterwards `damage` says where reading stopped early.

    `wanted(channel, schema) -> bool` picks the channels whose messages are yielded (all others are only counted in
    `counts`). `offset` is the byte offset of the top-level record being read (for error messages).
    """

    def __init__(self, path, *, wanted: Callable[[Channel, Schema | None], bool] | None = None) -> None:
        self.path = os.fspath(path)
        self.size = os.path.getsize(self.path)
        self.wanted = wanted
        self.schemas: dict[int, Schema] = {}
        self.channels: dict[int, Channel] = {}
        self.counts: dict[int, int] = {}
        self.damage: Damage | None = None
        self.clean_end = False
        self.offset = 0
        self._wanted_ids: dict[int, bool] = {}
        self._zstd = None

    def messages(self) -> Iterator[RawMessage]:
        check_magic(self.path)
        with open(self.path, "rb", buffering=0) as raw:
            f = io.BufferedReader(raw, buffer_size=1 << 20)
            f.read(len(MAGIC))
            pos = len(MAGIC)
            first = True
            while True:
                self.offset = pos
                head = f.read(_RECORD_HEAD.size)
                if len(head) == 0:
                    self.damage = Damage(pos, "the log ends without a data-end record (truncated)")
                    return
                if len(head) < _RECORD_HEAD.size:
                    self.damage = Damage(pos, f"truncated record header ({len(head)} of 9 bytes)")
                    return
                opcode, length = _RECORD_HEAD.unpack(head)
                remaining = self.size - pos - _RECORD_HEAD.size
                if opcode == 0:
                    self.damage = Damage(pos, "invalid record opcode 0x00")
                    return
                if length > remaining:
                    self.damage = Damage(pos, f"record (opcode 0x{opcode:02x}) claims {length} bytes but only "
                                              f"{remaining} remain (truncated or corrupt)")
                    return
                if first and opcode != _HEADER:
                    self.damage = Damage(pos, f"first record is opcode 0x{opcode:02x}, not a header")
                    return
                first = False
                if opcode in (_DATA_END, _FOOTER):
                    self.clean_end = True
                    return
                if opcode in (_SCHEMA, _CHANNEL, _MESSAGE, _CHUNK):
                    body = memoryview(f.read(length))
                else:
                    # Index, attachment, metadata, statistics and unknown records: not needed, skip unread.
                    f.seek(length, io.SEEK_CUR)
                    body = None
                pos += _RECORD_HEAD.size + length
                if body is None:
                    continue
                try:
                    if opcode == _CHUNK:
                        buf = self._decompress(body)
                        yield from self._records(memoryview(buf), in_chunk=True)
                    else:
                        yield from self._one(opcode, body)
                except _RecordError as exc:
                    self.damage = Damage(self.offset, str(exc))
                    return

    # -- internals -------------------------------------------------------------------------------------------

    def _decompress(self, body: memoryview) -> bytes:
        try:
            _start, _end, size, crc = _CHUNK_HEAD.unpack_from(body, 0)
            p = _CHUNK_HEAD.size
            (n,) = struct.unpack_from("<I", body, p)
            compression = bytes(body[p + 4:p + 4 + n]).decode()
            p += 4 + n
            (records_len,) = struct.unpack_from("<Q", body, p)
            p += 8
        except (struct.error, UnicodeDecodeError) as exc:
            raise _RecordError(f"corrupt chunk header ({exc})") from None
        data = body[p:p + records_len]
        if len(data) != records_len:
            raise _RecordError("chunk records run past the chunk")
        try:
            if compression == "":
                out = bytes(data)
            elif compression == "zstd":
                import zstandard

                if self._zstd is None:
                    self._zstd = zstandard.ZstdDecompressor()
                out = self._zstd.decompress(data, max_output_size=size)
            elif compression == "lz4":
                import lz4.frame

                out = lz4.frame.decompress(data)
            else:
                raise _RecordError(f"chunk compression {compression!r} is not supported")
        except _RecordError:
            raise
        except Exception as exc:  # the codecs raise their own error types on corrupt input
            raise _RecordError(f"chunk does not decompress ({compression}: {exc})") from None
        if len(out) != size:
            raise _RecordError(f"chunk decompresses to {len(out)} bytes, header says {size}")
        if crc != 0 and zlib.crc32(out) != crc:
            raise _RecordError("chunk CRC mismatch (corrupt data)")
        return out

    def _records(self, buf: memoryview, *, in_chunk: bool) -> Iterator[RawMessage]:
        p = 0
        n = len(buf)
        while p < n:
            if n - p < _RECORD_HEAD.size:
                raise _RecordError("chunk ends inside a record header")
            opcode, length = _RECORD_HEAD.unpack_from(buf, p)
            p += _RECORD_HEAD.size
            if length > n - p:
                raise _RecordError(f"record in chunk (opcode 0x{opcode:02x}) runs past the chunk")
            yield from self._one(opcode, buf[p:p + length])
            p += length

    def _one(self, opcode: int, body: memoryview) -> Iterator[RawMessage]:
        if opcode == _MESSAGE:
            if len(body) < _MESSAGE_HEAD.size:
                raise _RecordError("message record too short")
            channel_id, _seq, log_time, _pub = _MESSAGE_HEAD.unpack_from(body, 0)
            channel = self.channels.get(channel_id)
            if channel is None:
                raise _RecordError(f"message refers to unknown channel id {channel_id}")
            self.counts[channel_id] = self.counts.get(channel_id, 0) + 1
            want = self._wanted_ids.get(channel_id)
            schema = self.schemas.get(channel.schema_id) if channel.schema_id else None
            if want is None:
                want = self._wanted_ids[channel_id] = self.wanted is None or bool(self.wanted(channel, schema))
            if want:
                yield RawMessage(channel, schema, log_time, body[_MESSAGE_HEAD.size:])
        elif opcode == _SCHEMA:
            try:
                schema = Schema.read(ReadDataStream(io.BytesIO(bytes(body))))
            except Exception as exc:
                raise _RecordError(f"corrupt schema record ({exc})") from None
            self.schemas[schema.id] = schema
        elif opcode == _CHANNEL:
            try:
                channel = Channel.read(ReadDataStream(io.BytesIO(bytes(body))))
            except Exception as exc:
                raise _RecordError(f"corrupt channel record ({exc})") from None
            if channel.schema_id and channel.schema_id not in self.schemas:
                raise _RecordError(f"channel {channel.topic} refers to unknown schema id {channel.schema_id}")
            self.channels[channel.id] = channel
            self.counts.setdefault(channel.id, 0)
        # other records inside a chunk are not defined by the spec: ignored
