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
import time
from typing import TextIO

__all__ = ['Progress']


class Progress:
    """
    Text progress bar: count, percentage, elapsed time and estimated time left.

    Redraws in place on a terminal and prints a line every 10 % otherwise (logs, CI).
    """

    def __init__(self, total: int, label: str = '', stream: TextIO | None = None) -> None:
        self.total = max(total, 1)
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        self.done = 0
        self._start = time.monotonic()
        self._tty = hasattr(self.stream, 'isatty') and self.stream.isatty()
        self._last_decile = -1

    def advance(self, note: str = '') -> None:
        """Count one item done; ``note`` says which."""
        self.done += 1
        elapsed = time.monotonic() - self._start
        left = elapsed / self.done * (self.total - self.done)
        width = 30
        filled = int(width * self.done / self.total)
        line = (f'{self.label} [{"#" * filled}{"." * (width - filled)}] '
                f'{self.done}/{self.total} {100 * self.done / self.total:5.1f}% '
                f'{elapsed:6.1f}s elapsed, ~{left:5.1f}s left {note}')
        if self._tty:
            self.stream.write('\r' + line[:160].ljust(160))
            if self.done >= self.total:
                self.stream.write('\n')
        else:
            decile = int(10 * self.done / self.total)
            if decile != self._last_decile or self.done >= self.total:
                self._last_decile = decile
                self.stream.write(line + '\n')
        self.stream.flush()
