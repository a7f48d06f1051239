"""Decode Foxglove protobuf messages with only the schema that came with them (MCAP schema record or WebSocket
advertisement), as a Foxglove client does: no foxglove-sdk on this side."""
from __future__ import annotations

from pathlib import Path

from google.protobuf import descriptor_pb2, descriptor_pool, message_factory


def message_class(schema_name: str, file_descriptor_set: bytes):
    fds = descriptor_pb2.FileDescriptorSet.FromString(file_descriptor_set)
    pool = descriptor_pool.DescriptorPool()
    for fd in fds.file:
        pool.Add(fd)
    return message_factory.GetMessageClass(pool.FindMessageTypeByName(schema_name))


def read_mcap(path: Path) -> list[tuple[str, str, int, object]]:
    """Every message of an MCAP file as (topic, schema name, log_time ns, decoded protobuf message)."""
    from mcap.reader import make_reader

    classes: dict[int, object] = {}
    out = []
    with open(path, "rb") as f:
        for schema, channel, msg in make_reader(f).iter_messages(log_time_order=True):
            assert schema is not None and schema.encoding == "protobuf", channel.topic
            assert channel.message_encoding == "protobuf", channel.topic
            if schema.id not in classes:
                classes[schema.id] = message_class(schema.name, schema.data)
            decoded = classes[schema.id].FromString(msg.data)   # raises DecodeError on bytes the schema rejects
            out.append((channel.topic, schema.name, msg.log_time, decoded))
    return out
