# Copyright 2026 The svg_mppi_ros authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.
"""Where a stored figure came from: the command, the commit and the versions it ran with."""

from __future__ import annotations

import datetime
from importlib import metadata
import json
import os
from pathlib import Path
import platform
import subprocess
import sys
from typing import Sequence

__all__ = ['PACKAGES', 'provenance', 'record_provenance']

# The distributions whose version changes a result (ros-jazzy-rclpy is the PyPI name).
PACKAGES = ('numpy', 'pybullet', 'shapely', 'networkx', 'matplotlib', 'PyYAML', 'rosbags',
            'ros-jazzy-rclpy', 'hypothesis')


def _git(*args: str) -> str | None:
    here = Path(__file__).resolve().parents[2]
    try:
        out = subprocess.run(['git', *args], cwd=here, capture_output=True, text=True,
                             timeout=10)
    except (OSError, subprocess.TimeoutExpired):
        return None
    return out.stdout.strip() if out.returncode == 0 else None


def provenance(argv: Sequence[str]) -> dict:
    """
    Return the command, the commit and the versions.

    The commit is ``-dirty`` with local changes to tracked files outside ``docs/``: a
    resumed benchmark's own rows (and the docs) do not change what it computes.
    """
    commit = _git('rev-parse', 'HEAD')
    if commit is not None and _git('status', '--porcelain', '--untracked-files=no', '--',
                                   '.', ':(exclude)docs'):
        commit += '-dirty'
    versions = {}
    for name in PACKAGES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = None
    return {'started_utc': datetime.datetime.now(datetime.timezone.utc).isoformat(
                timespec='seconds'),
            'command': 'svg-mppi ' + ' '.join(argv), 'commit': commit or 'unknown (not a git '
            'checkout)', 'python': sys.version.split()[0], 'machine': platform.machine(),
            'cpus': os.cpu_count(), 'versions': versions}


def record_provenance(out_dir: str | Path, argv: Sequence[str]) -> Path:
    """
    Append this run's provenance to ``out_dir/provenance.json``.

    A list, one entry per invocation: a resumed benchmark whose rows came from two
    commits says so.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    path = out / 'provenance.json'
    runs = []
    if path.exists():
        try:
            runs = json.loads(path.read_text(encoding='utf-8')).get('runs', [])
        except (ValueError, AttributeError):
            runs = []
    runs.append(provenance(argv))
    tmp = path.with_name(path.name + '.tmp')
    tmp.write_text(json.dumps({'runs': runs}, indent=1) + '\n', encoding='utf-8')
    tmp.replace(path)
    return path
