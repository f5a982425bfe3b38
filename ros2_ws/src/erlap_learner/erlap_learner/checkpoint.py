"""Checkpoints: written atomically (temp file, fsync, rename) and read with torch.load(weights_only=True)."""

from __future__ import annotations

import io
import os
import random
import zipfile
from pathlib import Path

import numpy as np
import torch


def rng_state(np_rng: np.random.Generator) -> dict:
    """Every RNG a run draws from: torch, numpy (the learner's generator), Python's random."""
    return {'torch': torch.get_rng_state(), 'numpy': np_rng.bit_generator.state, 'python': random.getstate()}


def set_rng_state(state: dict, np_rng: np.random.Generator) -> None:
    torch.set_rng_state(state['torch'])
    np_rng.bit_generator.state = state['numpy']
    random.setstate(state['python'])


def to_bytes(state: dict) -> bytes:
    buffer = io.BytesIO()
    torch.save(state, buffer)
    return buffer.getvalue()


def content(data: bytes) -> dict[str, bytes]:
    """The records of a saved checkpoint without the random id torch.save stamps on every file: two saves
    of the same state have equal content."""
    with zipfile.ZipFile(io.BytesIO(data)) as archive:
        return {name: archive.read(name) for name in archive.namelist()
                if not name.endswith('/.data/serialization_id')}


def save(path: str | os.PathLike, state: dict) -> Path:
    """Write ``state`` to ``path`` so that a reader sees either the old file or the new one, never half."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f'.{path.name}.tmp-{os.getpid()}')
    with open(tmp, 'wb') as f:
        f.write(to_bytes(state))
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)
    return path


def load(path: str | os.PathLike) -> dict:
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f'no checkpoint at {path}')
    return torch.load(path, map_location='cpu', weights_only=True)
