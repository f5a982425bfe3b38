"""scripts/render really renders offscreen on CPU: PNG frames with content, and an MP4."""

from __future__ import annotations

import json
import subprocess

import imageio.v2 as imageio
import numpy as np

from erlap_nodes import ROOT


def test_render_writes_frames_and_a_video(tmp_path):
    sequence = tmp_path / 'seq.json'
    sequence.write_text(json.dumps([[3, [0.5]], [4, [0.0, 0.0, -1.0, 0.0]]]))    # open, then a micro-move
    out = tmp_path / 'render'
    result = subprocess.run([str(ROOT / 'scripts/render'), '--task', 'lift', '--seed', '1', '--sequence',
                             str(sequence), '--out', str(out)], capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr[-2000:]
    frames = sorted(out.glob('frame_*.png'))
    assert len(frames) == 1 + 1 + 2            # the start, then one frame per control step (l = 1, 2)
    first, last = imageio.imread(frames[0]), imageio.imread(frames[-1])
    assert first.shape[:2] == (480, 640) and first.std() > 10       # a scene, not a blank image
    assert not np.array_equal(first, last)                           # the arm moved
    assert (out / 'episode.mp4').stat().st_size > 1000
