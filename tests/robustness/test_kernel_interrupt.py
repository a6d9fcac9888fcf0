"""Ctrl-C and SIGTERM during a long compiled propagation end it at once, not when the kernel
returns: ``orbits propagate`` exits 130 (143) with its one line, the API raises
KeyboardInterrupt from ``propagate``, ``propagate_batch`` and ``propagate_to_event``, with
both methods.

Each run lasts a minute or more uninterrupted; the signal is sent once the child has spent
CPU time in the kernel (read from /proc), and the child must be gone well within that minute
(the bound is a deadline for the wait, not a speed measurement).
"""

import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

from robustness_helpers import environment, orbits_command
from robustness_helpers import warm  # noqa: F401  (autouse: the subprocesses find the cache)

pytestmark = pytest.mark.skipif(not os.path.isdir("/proc/self"), reason="reads /proc")

#: Seconds the child may take to end after the signal: the uninterrupted runs last over 60 s.
DEADLINE = 15.0
#: A planar state 0.01 from the Earth-Moon L4 (1.6 Taylor steps per time unit).
NEAR_L4 = ("0.49785", "0.8660254037844386", "0", "0")


WARM = textwrap.dedent("""
    import numpy as np
    from orbits import integrate

    state = np.array([0.49785, 0.8660254037844386, 0.0, 0.0])
    mu = 0.012150585609624
    for method in ("taylor", "DOP853"):
        integrate.propagate(state, 1.0, mu, method=method)
        integrate.propagate_batch(np.tile(state, (2, 1)), 1.0, mu, method=method)
    integrate.propagate_to_event(state, mu, "y", state[1], max_time=10.0)
""")


@pytest.fixture(scope="module", autouse=True)
def warm_kernels():
    """Load (or compile) every kernel the children run, in a child with their environment
    (so in the disk caches they read: this process's kernels may come from another cache),
    so that they spend their CPU time in the kernel, not in a compiler."""
    subprocess.run([sys.executable, "-c", WARM], env=environment(), check=True,
                   capture_output=True)


def _cpu_seconds(pid):
    with open(f"/proc/{pid}/stat") as fh:
        fields = fh.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")  # utime + stime


def _signal_when_busy(proc, sig, cpu, after_line=None):
    """Send ``sig`` once ``proc`` has used ``cpu`` seconds of CPU (counted from the line
    ``after_line`` on its stdout, when given: the kernel starts right after it).  Returns
    the time the signal was sent."""
    start = 0.0
    if after_line is not None:
        line = proc.stdout.readline()
        assert line.decode().strip() == after_line, (line, proc.stderr.read())
        start = _cpu_seconds(proc.pid)
    end = time.monotonic() + 120.0
    while _cpu_seconds(proc.pid) < start + cpu:
        assert proc.poll() is None and time.monotonic() < end, proc.communicate()
        time.sleep(0.02)
    sent = time.monotonic()
    proc.send_signal(sig)
    return sent


def _ended(proc, sent):
    """(returncode, stdout, stderr) of ``proc``, killed if it outlives :data:`DEADLINE`."""
    try:
        out, err = proc.communicate(timeout=DEADLINE - (time.monotonic() - sent))
    except subprocess.TimeoutExpired:
        proc.kill()
        out, err = proc.communicate()
        pytest.fail(f"still running {DEADLINE} s after the signal; stdout {out.decode()!r}, "
                    f"stderr {err.decode()[-2000:]!r}")
    return proc.returncode, out.decode(), err.decode()


@pytest.mark.slow
@pytest.mark.parametrize("sig, status, line", [(signal.SIGINT, 130, "orbits: interrupted"),
                                               (signal.SIGTERM, 143, "orbits: terminated")])
def test_a_signal_ends_a_long_orbits_propagate_at_once(sig, status, line):
    """``orbits propagate --time 1e8`` (about a minute of Taylor steps) signalled after a
    second in the kernel: its one line and exit status, no traceback, nothing on stdout."""
    proc = subprocess.Popen(
        orbits_command("propagate", "--state", *NEAR_L4, "--time", "1e8", "--max-steps",
                       "100000000"),
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=environment())
    sent = _signal_when_busy(proc, sig, cpu=2.5)  # the start-up takes about 1.2 s of CPU
    status_got, out, err = _ended(proc, sent)
    assert (status_got, out, err) == (status, "", line + "\n")


API_RUN = textwrap.dedent("""
    import sys
    import numpy as np
    from orbits import integrate
    from orbits.integrate import interrupt

    kind, method = sys.argv[1], sys.argv[2]
    state = np.array([0.49785, 0.8660254037844386, 0.0, 0.0])
    mu = 0.012150585609624
    long = dict(max_steps=10**9)
    # the same calls, short: numba's registries and the kernels load before "running"
    integrate.propagate(state, 1.0, mu, method=method)
    integrate.propagate_batch(np.tile(state, (4, 1)), 1.0, mu, method=method, workers=2)
    integrate.propagate_to_event(state, mu, "y", state[1], max_time=10.0)
    print("running", flush=True)
    try:
        if kind == "propagate":
            integrate.propagate(state, 1e8, mu, method=method, **long)
        elif kind == "batch":
            integrate.propagate_batch(np.tile(state, (4, 1)), 1e8, mu, method=method,
                                      workers=2, **long)
        else:  # a crossing that never comes: x = 0 is far from L4
            integrate.propagate_to_event(state, mu, "x", 0.0, max_time=1e8, **long)
    except KeyboardInterrupt:
        # a flag left set is cleared by the next run, which goes to its end
        after = integrate.propagate(state, 1.0, mu).steps > 0
        print("KeyboardInterrupt", after, interrupt.FLAG[0], flush=True)
        sys.exit(3)
    print("not interrupted")
""")


@pytest.mark.parametrize("kind, method", [
    ("propagate", "taylor"),
    pytest.param("propagate", "DOP853", marks=pytest.mark.slow),
    pytest.param("batch", "taylor", marks=pytest.mark.slow),
    pytest.param("batch", "DOP853", marks=pytest.mark.slow),
    pytest.param("event", "taylor", marks=pytest.mark.slow),
])
def test_ctrl_c_raises_keyboard_interrupt_from_a_long_propagation_at_once(kind, method):
    """Ctrl-C 0.3 s of CPU into a run of more than a minute: KeyboardInterrupt comes out of
    the call (caught by the script, exit 3), no traceback; the next propagation runs to its
    end and leaves the flag clear."""
    proc = subprocess.Popen([sys.executable, "-c", API_RUN, kind, method],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=environment())
    sent = _signal_when_busy(proc, signal.SIGINT, cpu=0.3, after_line="running")
    status, out, err = _ended(proc, sent)
    assert (status, out, err) == (3, "KeyboardInterrupt True 0\n", "")


MIDWAY_RUN = textwrap.dedent("""
    import signal
    import sys
    import numpy as np
    from orbits import build_model, build_torus_model, integrate

    def ctrl_c_midway(frame, event, arg):
        # SIGINT to this process once numba's unicode implementation, imported during its
        # registry load, has run past its first registrations (line 300 of its module)
        name = frame.f_code.co_filename
        if not (name.endswith("unicode.py") and "numba" in name):
            return None
        if event == "line" and frame.f_lineno > 300:
            sys.settrace(None)
            signal.raise_signal(signal.SIGINT)
            return None
        return ctrl_c_midway

    state = np.array([0.49785, 0.8660254037844386, 0.0, 0.0])
    mu = 0.012150585609624
    first = {"propagate": lambda: integrate.propagate(state, 1.0, mu, method="DOP853"),
             "build_torus_model": lambda: build_torus_model(mu, ("long", "vertical"), 3)}
    sys.settrace(ctrl_c_midway)
    try:
        first[sys.argv[1]]()
        print("not interrupted")
    except KeyboardInterrupt:
        print("KeyboardInterrupt")
    sys.settrace(None)
    print(integrate.propagate(state, 1.0, mu).steps, build_model(mu, "short", 3).order)
""")


@pytest.mark.parametrize("entry", [
    "propagate",
    pytest.param("build_torus_model", marks=pytest.mark.slow),
])
def test_ctrl_c_while_numba_loads_its_registries_leaves_numba_whole(entry):
    """Ctrl-C half-way through numba's first registry load (the first numba kernel call of a
    process: a DOP853 propagation, a torus build): KeyboardInterrupt comes out of the call
    once the load is done, and the next propagation and series build in the same process work
    (an interrupted load would make every later kernel call fail with "duplicate
    registration")."""
    done = subprocess.run([sys.executable, "-c", MIDWAY_RUN, entry], env=environment(),
                          capture_output=True, text=True, timeout=120)
    assert (done.returncode, done.stderr) == (0, ""), done.stderr[-2000:]
    interrupted, after = done.stdout.splitlines()
    steps, order = after.split()
    assert interrupted == "KeyboardInterrupt" and int(steps) > 0 and int(order) == 3
