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
"""The progress line: time left from measured run times, never silent for long."""

import io
import time

from svg_mppi_ros.bench.progress import Progress


def test_time_left_counts_measured_durations_and_the_runs_in_flight():
    stream = io.StringIO()
    with Progress(6, 'runs', stream=stream, workers=2, heartbeat=0) as progress:
        assert progress.left() is None                 # nothing measured yet
        progress.advance('a', duration=10.0)
        progress.advance('b', duration=30.0)
        # 4 to go, 2 of them running (half done each): (4 - 1) x 20 s / 2 workers.
        assert progress.in_flight() == 2
        assert abs(progress.left() - 30.0) < 1e-9
        progress.advance('c', duration=20.0)
        progress.advance('d', duration=20.0)
        progress.advance('e', duration=20.0)
        assert progress.in_flight() == 1
        assert abs(progress.left() - 0.5 * 20.0 / 2) < 1e-9
    lines = stream.getvalue().splitlines()
    assert lines and '2 running' in lines[0] and 'runs' in lines[0]


def test_a_long_run_is_never_silent():
    stream = io.StringIO()
    progress = Progress(3, 'runs', stream=stream, workers=2, heartbeat=0.3)
    time.sleep(1.6)
    progress.close()
    beats = stream.getvalue().splitlines()
    print(f'{len(beats)} heartbeat lines in 1.6 s (one per 0.3 s: 5)')
    assert len(beats) >= 3, beats                     # a line every 0.3 s with no run done
    assert all('0/3' in line and '2 running' in line for line in beats)
    after = len(stream.getvalue())
    time.sleep(0.5)
    assert len(stream.getvalue()) == after            # closed: quiet


def test_a_log_gets_a_line_every_tenth_not_every_item():
    stream = io.StringIO()
    with Progress(1000, 'cycles', stream=stream, heartbeat=3600) as progress:
        for _ in range(1000):
            progress.advance()
    assert len(stream.getvalue().splitlines()) == 10
