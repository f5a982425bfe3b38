"""Experience bags without ROS: rosbag2-format directories (metadata.yaml version 9 + .mcap, CDR).

``BagWriter`` records already-serialized (CDR) messages with the ``rosbags`` writer, embedding each
type's definition and RIHS01 hash, flushes complete MCAP chunks to disk on demand (so a killed
recorder loses at most what arrived since the last flush) and can split by size or duration.

A bag directory holds one or more segments, each a complete rosbag2 bag: the directory itself (the first
segment of an unsplit bag) and its subdirectories ``<name>_<i>`` (splits, and the segments a restarted
recorder continues with). A writer that finds segments already there repairs a torn one (``repair``
rebuilds the .mcap a killed recorder left, without summary or metadata.yaml, from its complete chunks)
and opens the next: it neither overwrites nor refuses. Messages it is handed again (the experience writers
keep their history for late joiners, and send it to a restarted recorder) are recognised by their bytes
and not written twice. ``segments`` lists a bag's segments in order for readers.
"""

from __future__ import annotations

import argparse
import hashlib
import os
import re
import shutil
import sys
import time
from collections.abc import Iterator
from pathlib import Path

from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore

MSG_PACKAGE = 'erlap_msgs'


def erlap_typestore(msg_dir: str | os.PathLike | None = None) -> Typestore:
    """ROS 2 Jazzy's standard types plus erlap_msgs, parsed from the installed .msg files."""
    if msg_dir is None:
        from ament_index_python.packages import get_package_share_directory
        msg_dir = Path(get_package_share_directory(MSG_PACKAGE)) / 'msg'
    store = get_typestore(Stores.ROS2_JAZZY)
    types = {}
    for path in sorted(Path(msg_dir).glob('*.msg')):
        types.update(get_types_from_msg(path.read_text(), f'{MSG_PACKAGE}/msg/{path.stem}'))
    store.register(types)
    return store


def holds_bag(path: Path) -> bool:
    return (path / 'metadata.yaml').is_file() or any(path.glob('*.mcap'))


def segment_index(bag: Path, path: Path) -> int:
    """0 for the bag directory itself, i for its subdirectory <name>_<i>."""
    return 0 if path == bag else int(path.name.rsplit('_', 1)[1])


def segments(bag: str | os.PathLike) -> list[Path]:
    """The segments of a bag directory in recording order: itself if it holds a bag, then <name>_<i>."""
    bag = Path(bag)
    pattern = re.compile(rf'{re.escape(bag.name)}_\d+')
    found = [bag] if holds_bag(bag) else []
    if bag.is_dir():
        subdirs = [p for p in bag.iterdir() if p.is_dir() and pattern.fullmatch(p.name) and holds_bag(p)]
        found += sorted(subdirs, key=lambda p: segment_index(bag, p))
    return found


class BagWriter:
    def __init__(self, path: str | os.PathLike, topics: dict[str, str], typestore: Typestore,
                 split_bytes: int = 0, split_seconds: float = 0.0):
        """``topics``: topic -> message type (e.g. erlap_msgs/msg/Transition). A new unsplit bag is ``path``
        itself; splits, and the segments of a continued bag, are ``<path>/<name>_<i>``."""
        self.base, self.topics, self.typestore = Path(path), topics, typestore
        self.split_bytes, self.split_seconds = split_bytes, split_seconds
        existing = segments(self.base)
        self.repaired = {p: repair(p, typestore) for p in existing if not (p / 'metadata.yaml').is_file()}
        self.index = segment_index(self.base, existing[-1]) + 1 if existing else 0
        self.continued = bool(existing)
        self.recorded = recorded_digests(existing)      # what earlier segments hold, by content
        self.duplicates = 0
        self.messages = 0
        self.bags: list[Path] = []
        self._open()

    def _open(self) -> None:
        if self.index == 0 and not (self.split_bytes or self.split_seconds):
            path = self.base
        else:
            path = self.base / f'{self.base.name}_{self.index}'
            self.base.mkdir(parents=True, exist_ok=True)
        self.writer = Writer(path, version=9, storage_plugin=StoragePlugin.MCAP)
        self.writer.open()
        self.connections = {topic: self.writer.add_connection(topic, msgtype, typestore=self.typestore)
                            for topic, msgtype in self.topics.items()}
        self.bags.append(path)
        self.opened = time.monotonic()
        self.written_bytes = 0

    def write(self, topic: str, timestamp_ns: int, data: bytes) -> bool:
        """Record one serialized message; False (and nothing written) if an earlier segment holds it."""
        if self.recorded and digest(data) in self.recorded:
            self.duplicates += 1
            return False
        self.writer.write(self.connections[topic], timestamp_ns, data)
        self.messages += 1
        self.written_bytes += len(data)
        if (self.split_bytes and self.written_bytes >= self.split_bytes) or \
                (self.split_seconds and time.monotonic() - self.opened >= self.split_seconds):
            self.writer.close()
            self.index += 1
            self._open()
        return True

    def flush(self) -> None:
        """Write the pending chunk and push it to disk. rosbags has no public flush, so this reaches into
        its MCAP storage writer (``close_chunk`` and the file object), both stable since rosbags 0.9."""
        storage = self.writer.storage
        if storage.chunk.bio.tell():
            storage.close_chunk()
        storage.bio.flush()
        os.fsync(storage.bio.fileno())

    def close(self) -> None:
        self.writer.close()


def read_messages(bag: str | os.PathLike, msgtypes) -> Iterator[tuple[str, object]]:
    """(msgtype, message) for every message of ``msgtypes`` in a bag's segments, in recording order. Each
    segment is read with the definitions it was recorded with: a run resumed on newer code appends a
    segment whose messages may carry fields the earlier ones lack."""
    from rosbags.highlevel import AnyReader
    parts = segments(bag)
    if not parts:
        raise FileNotFoundError(f'no bag in {bag}')
    for part in parts:
        with AnyReader([part]) as reader:
            connections = [c for c in reader.connections if c.msgtype in msgtypes]
            for connection, _, raw in reader.messages(connections=connections):
                yield connection.msgtype, reader.deserialize(raw, connection.msgtype)


def digest(data: bytes) -> bytes:
    return hashlib.blake2b(data, digest_size=16).digest()


def recorded_digests(parts: list[Path]) -> set[bytes]:
    """Digests of every message in ``parts`` (complete bags)."""
    if not parts:
        return set()
    from rosbags.highlevel import AnyReader
    with AnyReader(parts) as reader:
        return {digest(raw) for _, _, raw in reader.messages()}


def mcap_files(bag: str | os.PathLike) -> list[Path]:
    """A bag directory's .mcap files in order; FileNotFoundError if it has none."""
    files = sorted(Path(bag).glob('*.mcap'))
    if not files:
        raise FileNotFoundError(f'no .mcap file in {bag}')
    return files


def complete_records(files: list[Path]) -> tuple[dict, dict, list]:
    """The schemas, channels and messages of whole chunks in a bag's .mcap files: what survives if the
    writer dies now (the files may still be growing)."""
    from mcap.records import Channel, Chunk, Message, Schema
    from mcap.stream_reader import StreamReader, breakup_chunk

    schemas, channels, messages = {}, {}, []

    def take(record) -> None:
        if isinstance(record, Schema):
            schemas[record.id] = record
        elif isinstance(record, Channel):
            channels[record.id] = record
        elif isinstance(record, Message):
            messages.append(record)

    for path in files:
        with open(path, 'rb') as f:
            try:
                for record in StreamReader(f, skip_magic=False, emit_chunks=True).records:
                    if isinstance(record, Chunk):
                        for inner in breakup_chunk(record, validate_crc=True):
                            take(inner)
                    else:
                        take(record)
            except Exception:      # noqa: BLE001 - a torn last record (any parse error) ends the scan
                pass
    return schemas, channels, messages


def repair(bag: str | os.PathLike, typestore: Typestore | None = None) -> int:
    """Rebuild a bag from the complete records of its .mcap (schemas, channels, messages of whole
    chunks) and write a fresh metadata.yaml. The original file is kept as ``<name>.mcap.damaged``.
    Returns the number of messages recovered."""
    bag = Path(bag)
    files = mcap_files(bag)
    schemas, channels, messages = complete_records(files)
    damaged = bag / 'damaged'
    damaged.mkdir(exist_ok=True)
    for path in files:
        shutil.move(str(path), damaged / (path.name + '.damaged'))
    meta = bag / 'metadata.yaml'
    if meta.exists():
        shutil.move(str(meta), damaged / 'metadata.yaml')
    scratch = bag.parent / f'.{bag.name}.repair'
    shutil.rmtree(scratch, ignore_errors=True)
    rebuilt = scratch / bag.name          # same name, so metadata.yaml names the right file after the move
    writer = Writer(rebuilt, version=9, storage_plugin=StoragePlugin.MCAP)
    writer.open()
    connections = {}
    for cid, channel in sorted(channels.items()):
        schema = schemas[channel.schema_id]
        connections[cid] = writer.add_connection(channel.topic, schema.name, msgdef=schema.data.decode(),
                                                 rihs01=_rihs01(schema.name, typestore),
                                                 serialization_format=channel.message_encoding)
    for message in messages:
        if message.channel_id in connections:
            writer.write(connections[message.channel_id], message.log_time, message.data)
    writer.close()
    for item in rebuilt.iterdir():
        shutil.move(str(item), bag / item.name)
    shutil.rmtree(scratch)
    return len(messages)


def _rihs01(msgtype: str, typestore: Typestore | None) -> str:
    if typestore is None or msgtype not in typestore.fielddefs:
        return ''
    return typestore.hash_rihs01(msgtype)


def main(argv=None) -> int:
    """``repair_bag <bag>``: restore every segment a killed recorder left without metadata.yaml."""
    parser = argparse.ArgumentParser(description='Rebuild the segments of a bag that a killed recorder left from '
                                                 'their complete chunks and write fresh metadata.yaml files (the '
                                                 'damaged files are kept in <segment>/damaged/).')
    parser.add_argument('bag')
    args = parser.parse_args(argv)
    torn = [p for p in segments(args.bag) if not (p / 'metadata.yaml').is_file()]
    if not segments(args.bag):
        print(f'repair_bag: no bag in {args.bag}', file=sys.stderr)
        return 1
    store = erlap_typestore()
    for path in torn:
        print(f'{path}: {repair(path, store)} messages recovered; metadata.yaml rewritten')
    if not torn:
        print(f'{args.bag}: every segment is complete; nothing to repair')
    return 0


if __name__ == '__main__':
    sys.exit(main())
