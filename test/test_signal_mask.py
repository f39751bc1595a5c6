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
"""A physics worker starts with SIGINT blocked, so a Ctrl-C while it imports is never raised."""

import subprocess
import sys
import textwrap

# In a fresh interpreter: the resource tracker must not be running yet (it is what
# unblocked SIGINT), and the worker is started the way the controller starts its own.
SCRIPT = textwrap.dedent("""
    import multiprocessing as mp
    from pathlib import Path
    from svg_mppi_ros.nodes.process import block_sigint, capture_stop_signals

    def report(conn):
        status = Path('/proc/self/status').read_text().splitlines()
        conn.send([line for line in status if line.startswith('SigBlk:')][0])

    if __name__ == '__main__':
        capture_stop_signals()
        context = mp.get_context('spawn')
        with block_sigint():
            from multiprocessing import shared_memory
            segment = shared_memory.SharedMemory(create=True, size=64)  # starts the tracker
            parent, child = context.Pipe()
            proc = context.Process(target=report, args=(child,))
            proc.start()
        print(parent.recv())
        proc.join()
        segment.close()
        segment.unlink()
""")


def test_a_worker_started_under_block_sigint_begins_with_sigint_blocked(tmp_path):
    script = tmp_path / 'spawn.py'
    script.write_text(SCRIPT)
    done = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                          timeout=60)
    assert done.returncode == 0, done.stderr
    mask = int(done.stdout.split()[-1], 16)
    assert mask & (1 << 1), f'SIGINT not blocked in the worker: {done.stdout!r}'


def test_a_second_signal_inside_the_first_handler_does_not_deadlock():
    # SIGTERM twice (the launch's and the kernel's when its parent dies): the second
    # handler ran while the first held Event.set's lock, and waited for it for ever.
    import signal
    import threading
    from svg_mppi_ros.nodes.process import StopRequest
    stop = StopRequest()
    original, inner = stop._event.set, []

    def set_and_signal_again():
        with stop._event._cond:                 # as Event.set holds its lock ...
            if not inner:
                inner.append(True)
                stop._handle(signal.SIGTERM, None)   # ... when the second signal lands
        original()

    stop._event.set = set_and_signal_again
    first = threading.Thread(target=stop._handle, args=(signal.SIGTERM, None), daemon=True)
    first.start()
    first.join(5.0)
    assert not first.is_alive(), "the second handler waited for the first one's lock"
    assert inner and stop.requested and stop.signal == signal.SIGTERM
    assert stop.wait(0.0)
