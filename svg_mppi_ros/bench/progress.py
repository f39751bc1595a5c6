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
"""A dependency-free progress bar for long benchmark runs (written to stderr)."""

from __future__ import annotations

import sys
import threading
import time
from typing import TextIO

__all__ = ['Progress']


class Progress:
    """
    Text progress: count, percentage, items in flight, elapsed time and time left.

    The time left is estimated from the measured durations of the finished items, with
    ``workers`` of them running at once (an item in flight counts as half done). The line
    is redrawn in place on a terminal on every item; elsewhere (logs, CI) a new line is
    written every 10 % and whenever ``heartbeat`` seconds have passed since the last. A
    background thread writes it too when nothing finished for ``heartbeat`` seconds, so
    a long run is never silent. Use it as a context manager (or call ``close``).
    """

    def __init__(self, total: int, label: str = '', stream: TextIO | None = None,
                 workers: int = 1, heartbeat: float = 10.0) -> None:
        self.total = max(total, 1)
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        self.workers = max(1, workers)
        self.done = 0
        self.note = ''
        self._durations: list[float] = []
        self._start = time.monotonic()
        self._tty = hasattr(self.stream, 'isatty') and self.stream.isatty()
        self._heartbeat = heartbeat
        self._written = self._start
        self._decile = 0
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread = None
        if heartbeat > 0:
            self._thread = threading.Thread(target=self._beat, args=(heartbeat,),
                                            name='progress', daemon=True)
            self._thread.start()

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        """Stop the heartbeat (the last line stays)."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=1.0)
            self._thread = None

    def advance(self, note: str = '', duration: float | None = None) -> None:
        """Count one item done; ``note`` says which, ``duration`` how long it took [s]."""
        with self._lock:
            self.done += 1
            self.note = note
            if duration is not None:
                self._durations.append(duration)
            self._write()
        if self.done >= self.total:
            self.close()

    def in_flight(self) -> int:
        """Return how many items are running now (at most ``workers``)."""
        return min(self.workers, self.total - self.done)

    def left(self) -> float | None:
        """Return the estimated seconds left, or ``None`` before anything finished."""
        elapsed = time.monotonic() - self._start
        if self._durations:
            mean = sum(self._durations) / len(self._durations)
        elif self.done:
            mean = elapsed * self.workers / self.done
        else:
            return None
        remaining = self.total - self.done - 0.5 * self.in_flight()
        return max(0.0, remaining * mean / self.workers)

    def _beat(self, period: float) -> None:
        while not self._stop.wait(min(1.0, period)):
            with self._lock:
                quiet = time.monotonic() - self._written
                if self.done < self.total and quiet >= period:
                    self._write(heartbeat=True)

    def _write(self, heartbeat: bool = False) -> None:
        elapsed = time.monotonic() - self._start
        left = self.left()
        width = 30
        filled = int(width * self.done / self.total)
        eta = f'~{_clock(left)} left' if left is not None else 'time left: after the first'
        running = f', {self.in_flight()} running' if self.done < self.total else ''
        line = (f'{self.label} [{"#" * filled}{"." * (width - filled)}] '
                f'{self.done}/{self.total} {100 * self.done / self.total:5.1f}%{running}, '
                f'{_clock(elapsed)} elapsed, {eta}'
                f'{"" if heartbeat else " " + self.note}')
        now = time.monotonic()
        if self._tty:
            self.stream.write('\r' + line[:160].ljust(160))
            if self.done >= self.total:
                self.stream.write('\n')
        else:
            decile = int(10 * self.done / self.total)
            if not (heartbeat or decile != self._decile or self.done >= self.total
                    or now - self._written >= self._heartbeat > 0):
                return
            self._decile = decile
            self.stream.write(line + '\n')
        self._written = now
        self.stream.flush()


def _clock(seconds: float) -> str:
    """Return seconds as 42s, 3m05s or 1h02m."""
    seconds = int(round(seconds))
    if seconds < 60:
        return f'{seconds}s'
    if seconds < 3600:
        return f'{seconds // 60}m{seconds % 60:02d}s'
    return f'{seconds // 3600}h{seconds % 3600 // 60:02d}m'
