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
"""Shared fixtures: inline worlds written to tmp_path, and a ROS-safe environment."""

import os
from pathlib import Path
import signal

import pytest
from rosgraph import graph, install, probe, vicon  # noqa: F401 - fixtures of the ROS graph tests
import yaml

# Any test that joins a ROS graph stays on this machine (DDS discovery on loopback).
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.setdefault('ROS_DOMAIN_ID', str(20 + os.getpid() % 150))

# A shell starts a background job (`make test &`, nohup, some CI runners) with SIGINT
# ignored, and an ignored signal stays ignored across exec: every process a test starts
# would then ignore SIGINT, and the tests that send it to a launch process alone, as
# systemd or `kill -INT` does, would judge a launch that never saw it. The suite gives
# its children SIGINT at its default, as a terminal or systemd does.
if signal.getsignal(signal.SIGINT) == signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)

REPO = Path(__file__).resolve().parents[1]
WORLDS = REPO / 'config' / 'worlds'

# The MPPI seed of every test that closes a loop through physics (in process, and the
# controller node's `seed` parameter in the graph tests). Contact dynamics are chaotic: a
# test must hold for any seed, and `SVG_MPPI_TEST_SEED=7 make test` checks that it does.
TEST_SEED = int(os.environ.get('SVG_MPPI_TEST_SEED', '0'))


def children(pid):
    """Return the pids whose parent is ``pid`` (from /proc)."""
    found = []
    for stat in Path('/proc').glob('[0-9]*/stat'):
        try:
            fields = stat.read_text().rsplit(')', 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            found.append(int(stat.parent.name))
    return found


def seeds(n):
    """Return ``n`` MPPI seeds for a test judged over several (from TEST_SEED on)."""
    return [TEST_SEED * 100 + k for k in range(n)]


def corridor(obstacles, length=6.0, width=2.0, goal=None, start=None):
    """Return a world document: a walled corridor along x with the given obstacles."""
    walls = [
        {'name': 'wall_south', 'size': [length + 0.2, 0.1, 0.5], 'pose': [length / 2, -0.05, 0.0],
         'static': True},
        {'name': 'wall_north', 'size': [length + 0.2, 0.1, 0.5],
         'pose': [length / 2, width + 0.05, 0.0], 'static': True},
        {'name': 'wall_west', 'size': [0.1, width, 0.5], 'pose': [-0.05, width / 2, 0.0],
         'static': True},
        {'name': 'wall_east', 'size': [0.1, width, 0.5], 'pose': [length + 0.05, width / 2, 0.0],
         'static': True},
    ]
    return {
        'name': 'corridor',
        'bounds': {'x': [0.0, length], 'y': [0.0, width]},
        'goal': goal or [length - 0.7, width / 2],
        'robot': {'name': 'dingo', 'start': start or [0.7, width / 2, 0.0]},
        'obstacles': walls + list(obstacles),
    }


@pytest.fixture
def write_world(tmp_path):
    """Write a world document to a YAML file in tmp_path and return its path."""
    def write(doc, name='world.yaml'):
        path = tmp_path / name
        path.write_text(yaml.safe_dump(doc, sort_keys=False), encoding='utf-8')
        return path
    return write
