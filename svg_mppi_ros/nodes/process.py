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
"""
A node process's life: how a signal stops it, and what happens when its starter goes.

Python turns SIGINT into a ``KeyboardInterrupt`` raised wherever the main thread happens
to be; rclpy's own handler also shuts the context down under the executor. Raised inside
rclpy (constructing a ``Task``, taking a message) it leaves half-built objects whose
destructors print, and the node's clean-up races the context. Here a signal is only a
request: SIGINT and SIGTERM set :data:`STOP`, and the node's loop ends at its next turn
and cleans up in order. The entry points (``ros2 run svg_mppi_ros <node>``) install it
before anything heavy is imported, so a signal during start-up is a request too.

This module imports nothing but the standard library: it runs first.
"""

from __future__ import annotations

import contextlib
import importlib
import os
import signal
import sys
import threading

__all__ = ['HELD_SIGNALS', 'NODES', 'STOP', 'StopRequest', 'block_sigint',
           'capture_stop_signals', 'entry', 'held_popen', 'held_start_prefix',
           'stop_with_parent']

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)

#: The package's executables, as ``ros2 run svg_mppi_ros NAME`` starts them.
NODES = ('controller', 'global_planner', 'movability_monitor', 'mock_vicon')

#: ``env`` options that start a node with SIGINT and SIGTERM at their defaults and blocked.
HELD_SIGNALS = ('--default-signal=INT,TERM', '--block-signal=INT,TERM')


class StopRequest:
    """
    SIGINT or SIGTERM received: a flag, never an exception.

    :attr:`signal` is the first signal received (None until one arrives).
    """

    def __init__(self) -> None:
        self._event = threading.Event()
        self._requested = False
        self.signal: int | None = None
        self.installed = False

    @property
    def requested(self) -> bool:
        """Whether a stop has been asked for."""
        return self._requested or self._event.is_set()

    def request(self, signum: int | None = None) -> None:
        """
        Ask for a stop (what the signal handler does); later requests change nothing.

        The plain flag is set before the event: a second signal that lands while the first
        handler is inside ``Event.set`` (holding its lock) returns here at once instead of
        waiting for that lock in the same thread for ever (a monitor hung so on SIGTERM).
        """
        if self._requested:
            return
        self._requested = True
        if self.signal is None and signum is not None:
            self.signal = signum
        self._event.set()

    def wait(self, timeout: float | None = None) -> bool:
        """Wait up to ``timeout`` seconds for a stop; return whether one was asked for."""
        return self._event.wait(timeout)

    def _handle(self, signum, _frame) -> None:
        self.request(signum)


STOP = StopRequest()


def capture_stop_signals(stop: StopRequest = STOP) -> StopRequest:
    """
    Make SIGINT and SIGTERM set ``stop`` instead of interrupting (main thread; idempotent).

    Also makes the process stop when the one that started it ends (:func:`stop_with_parent`).
    A signal held since the process began (started with :func:`held_start_prefix`) is
    taken here, as a request, once the handlers are in.
    """
    if stop.installed or threading.current_thread() is not threading.main_thread():
        return stop
    for signum in STOP_SIGNALS:
        signal.signal(signum, stop._handle)
    stop.installed = True
    signal.pthread_sigmask(signal.SIG_UNBLOCK, STOP_SIGNALS)
    stop_with_parent(stop)
    return stop


_PREFIX: list[tuple[str, ...]] = []


def held_start_prefix() -> tuple[str, ...]:
    """
    Return the command prefix that holds a stop signal until the node can take it.

    Between exec and its entry point a Python process cannot take a signal as a request:
    before the interpreter's own handler SIGINT kills it (code -2); then, until the
    entry point's, it raises ``KeyboardInterrupt`` in whatever the interpreter is
    importing (a traceback); and where the interpreter re-executes itself while starting
    (the ROS wheels from PyPI do, to set the library path) the signal is lost and the
    node runs on. Started through ``env`` with SIGINT and SIGTERM blocked (and at their
    defaults, even under a parent that ignores them, as a shell's background job does),
    the signal waits in the kernel until :func:`capture_stop_signals` unblocks it: a stop
    request at any moment. Empty where ``env`` lacks the options (coreutils before 8.31).
    """
    if not _PREFIX:
        import shutil
        import subprocess
        env = shutil.which('env')
        try:
            ok = env is not None and subprocess.run(
                [env, *HELD_SIGNALS, 'true'], stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL, timeout=10).returncode == 0
        except (OSError, subprocess.SubprocessError):
            ok = False
        _PREFIX.append((env, *HELD_SIGNALS) if ok else ())
    return _PREFIX[0]


def held_popen(cmd, **kwargs):
    """
    ``subprocess.Popen(cmd, **kwargs)`` for a node: stop signals held from fork to its handlers.

    The calling thread blocks SIGINT and SIGTERM while it forks, so the child inherits
    the mask from its first instruction (``env``'s own start included), and
    :func:`held_start_prefix` sets their dispositions to the defaults.
    """
    import subprocess
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, STOP_SIGNALS)
    try:
        return subprocess.Popen([*held_start_prefix(), *cmd], **kwargs)
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


def stop_with_parent(stop: StopRequest = STOP) -> bool:
    """
    Have the kernel send SIGTERM when the parent process ends (Linux); return if it will.

    A launch service killed or sent SIGTERM ends without stopping its nodes (it says
    "using SIGTERM can result in orphaned processes"); an orphaned controller would keep
    commanding the base. With this, a node whose starter is gone stops cleanly. If the
    parent ended before the request took effect, the stop is asked for at once.
    """
    if not sys.platform.startswith('linux'):
        return False
    import ctypes                    # here, not at the top: after the handlers are in
    parent = os.getppid()
    try:
        libc = ctypes.CDLL(None, use_errno=True)        # the interpreter's own libc
        pr_set_pdeathsig = 1
        if libc.prctl(pr_set_pdeathsig, int(signal.SIGTERM), 0, 0, 0) != 0:
            return False
    except (OSError, AttributeError):
        return False
    if os.getppid() != parent:          # it ended in between: nobody will send the signal
        stop.request(signal.SIGTERM)
    return True


@contextlib.contextmanager
def block_sigint():
    """
    Start child processes with SIGINT blocked from their first instruction (main thread).

    Ctrl-C in a terminal reaches the whole process group. A worker still importing its
    modules would die of it with a ``KeyboardInterrupt`` traceback. A child inherits the
    signal mask of the thread that starts it, through exec, so with SIGINT blocked here
    the child can never be interrupted before it ignores the signal itself (as the
    MPPI physics workers do first thing). The disposition here stays the stop handler,
    so a SIGINT meant for this process is never lost: it is held until unblocked, or
    taken by another thread's handler.

    multiprocessing's resource tracker is started first, outside the block: starting it
    (the first shared-memory segment does) unblocks SIGINT and SIGTERM in the calling
    thread whatever the mask was before, which let a Ctrl-C reach workers still
    importing (found by ``svg-mppi bench shutdown``).
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    from multiprocessing import resource_tracker
    resource_tracker.ensure_running()
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


def entry(module: str) -> int:
    """Capture the stop signals, then import ``module`` and run its ``main()``."""
    capture_stop_signals()
    return importlib.import_module(module).main()


def global_planner() -> int:
    """``ros2 run svg_mppi_ros global_planner``."""
    return entry('svg_mppi_ros.nodes.global_planner')


def controller() -> int:
    """``ros2 run svg_mppi_ros controller``."""
    return entry('svg_mppi_ros.nodes.controller')


def movability_monitor() -> int:
    """``ros2 run svg_mppi_ros movability_monitor``."""
    return entry('svg_mppi_ros.nodes.movability_monitor')


def mock_vicon() -> int:
    """``ros2 run svg_mppi_ros mock_vicon``."""
    return entry('svg_mppi_ros.nodes.mock_vicon')
