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
class LostRange:
    """A stretch of the log that was skipped: from byte `offset` to `resume_offset` (None: to the end of the file);
    start_ns / end_ns: log times of the messages it held, when a chunk header or the chunk index says so."""

    offset: int
    resume_offset: int | None
    detail: str
    start_ns: int | None = None
    end_ns: int | None = None

    def describe(self) -> str:
        when = "" if self.start_ns is None else f", messages stamped {self.start_ns}..{self.end_ns} ns lost"
        to = "the end" if self.resume_offset is None else f"byte {self.resume_offset}"
        return f"byte offset {self.offset}: {self.detail} (skipped to {to}{when})"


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
        self.lost: list[LostRange] = []
        self.clean_end = False
        self.offset = 0
        self._wanted_ids: dict[int, bool] = {}
        self._zstd = None

    def messages(self) -> Iterator[RawMessage]:
        check_magic(self.path)
        index = _chunk_index(self.path)          # [(offset, length, start_ns, end_ns)] from the summary, or None
        if index is not None:
            schemas, channels = index[1], index[2]
            self.schemas.update(schemas)
            for cid, ch in channels.items():
                self.channels[cid] = ch
                self.counts.setdefault(cid, 0)
            index = index[0]
        with open(self.path, "rb", buffering=0) as raw:
            f = io.BufferedReader(raw, buffer_size=1 << 20)
            f.read(len(MAGIC))
            pos = len(MAGIC)
            first = True
            while True:
                self.offset = pos
                f.seek(pos)
                head = f.read(_RECORD_HEAD.size)
                problem = None
                length = 0
                opcode = -1
                if len(head) == 0:
                    problem = "the log ends without a data-end record (truncated)"
                elif len(head) < _RECORD_HEAD.size:
                    problem = f"truncated record header ({len(head)} of 9 bytes)"
                else:
                    opcode, length = _RECORD_HEAD.unpack(head)
                    remaining = self.size - pos - _RECORD_HEAD.size
                    if opcode == 0:
                        problem = "invalid record opcode 0x00"
                    elif length > remaining:
                        problem = (f"record (opcode 0x{opcode:02x}) claims {length} bytes but only {remaining} "
                                   f"remain (truncated or corrupt)")
                    elif first and opcode != _HEADER:
                        problem = f"first record is opcode 0x{opcode:02x}, not a header"
                if problem is not None:
                    # The record's own length cannot be trusted: resume at the next chunk the index (or a scan)
                    # finds; a header-less start still lets chunks further on be read.
                    nxt = self._next_chunk(pos, index)
                    self._lose(pos, nxt, problem, index)
                    if nxt is None:
                        return
                    first = False
                    pos = nxt
                    continue
                first = False
                if opcode in (_DATA_END, _FOOTER):
                    self.clean_end = True
                    return
                if opcode in (_SCHEMA, _CHANNEL, _MESSAGE, _CHUNK):
                    body = memoryview(f.read(length))
                else:
                    # Index, attachment, metadata, statistics and unknown records: not needed, skip unread.
                    body = None
                pos += _RECORD_HEAD.size + length
                if body is None:
                    continue
                counts_before = dict(self.counts) if opcode == _CHUNK else None
                try:
                    if opcode == _CHUNK:
                        buf = self._decompress(body)
                        # A chunk is checked whole before any of its messages is handed out, so a chunk is either
                        # read entirely or skipped entirely (the index and frame passes agree on what exists).
                        msgs = list(self._records(memoryview(buf), in_chunk=True))
                        yield from msgs
                    else:
                        yield from self._one(opcode, body)
                except _RecordError as exc:
                    if counts_before is not None:
                        self.counts = counts_before      # the skipped chunk's messages were never delivered
                    start_ns = end_ns = None
                    if opcode == _CHUNK and len(body) >= 16:
                        start_ns, end_ns = struct.unpack_from("<QQ", body, 0)
                    self._lose(self.offset, pos, str(exc), index, start_ns=start_ns, end_ns=end_ns)
                    continue

    def _lose(self, offset: int, resume: int | None, detail: str, index, *, start_ns=None, end_ns=None) -> None:
        if start_ns is None and index:
            for off, length, s0, s1 in index:
                if off <= offset < off + length + _RECORD_HEAD.size:
                    start_ns, end_ns = s0, s1
        if resume is None and index and start_ns is None:
            later = [(s0, s1) for off, _l, s0, s1 in index if off >= offset]
            if later:
                start_ns, end_ns = min(s for s, _ in later), max(e for _, e in later)
        self.lost.append(LostRange(offset, resume, detail, start_ns, end_ns))
        if self.damage is None:
            self.damage = Damage(offset, detail)

    def _next_chunk(self, pos: int, index) -> int | None:
        """Offset of the next chunk after a damaged record at `pos`: from the chunk index, else by a scan."""
        if index is not None:
            later = [off for off, *_ in index if off > pos]
            return min(later) if later else None
        return _resync(self.path, pos + 1, self.size)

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
                raise _RecordError(f"message refers to unknown channel id {channel_id} (its channel record was "
                                   f"lost or never written)")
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


_KNOWN_COMPRESSION = (b"", b"zstd", b"lz4")


def _plausible_chunk(buf, p: int, size: int) -> bool:
    """Whether a well-formed chunk record starts at buf[p] (opcode, lengths that agree, a known compression)."""
    if p + _RECORD_HEAD.size + _CHUNK_HEAD.size + 4 > len(buf):
        return False
    opcode, length = _RECORD_HEAD.unpack_from(buf, p)
    if opcode != _CHUNK or length > size - p - _RECORD_HEAD.size:
        return False
    q = p + _RECORD_HEAD.size
    _s, _e, usize, _crc = _CHUNK_HEAD.unpack_from(buf, q)
    q += _CHUNK_HEAD.size
    (n,) = struct.unpack_from("<I", buf, q)
    if n > 8 or q + 4 + n + 8 > len(buf):
        return False
    comp = bytes(buf[q + 4:q + 4 + n])
    if comp not in _KNOWN_COMPRESSION:
        return False
    (records_len,) = struct.unpack_from("<Q", buf, q + 4 + n)
    return records_len == length - (_CHUNK_HEAD.size + 4 + n + 8) and usize < (1 << 34)


def _resync(path, start: int, size: int) -> int | None:
    """The first offset >= start where a well-formed chunk header begins, or None (a linear scan of the file)."""
    import mmap

    if start >= size:
        return None
    with open(path, "rb") as f:
        with mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ) as buf:
            p = start
            while True:
                p = buf.find(b"\x06", p)
                if p < 0:
                    return None
                if _plausible_chunk(buf, p, size):
                    return p
                p += 1


def _chunk_index(path):
    """(chunks [(offset, length, start_ns, end_ns)] sorted, schemas, channels) from the summary section, or None
    when the file has no readable footer / summary (a truncated log)."""
    try:
        from mcap.reader import SeekingReader

        with open(path, "rb") as f:
            summary = SeekingReader(f, validate_crcs=False).get_summary()
    except Exception:   # a damaged or missing footer: there is no index to trust
        return None
    if summary is None or not summary.chunk_indexes:
        return None
    chunks = sorted((int(c.chunk_start_offset), int(c.chunk_length), int(c.message_start_time),
                     int(c.message_end_time)) for c in summary.chunk_indexes)
    return chunks, dict(summary.schemas), dict(summary.channels)
