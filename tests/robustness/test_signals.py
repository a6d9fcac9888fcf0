"""Signals and interrupts: SIGINT, SIGTERM and SIGKILL during writes (``orbits data --quick``
in a subprocess, and a group write of large files, signalled at several moments) leave every
file wholly old or wholly new; SIGKILL of ``orbits convergence --workers 2`` leaves no worker or
resource-tracker process; Ctrl-C prints one line and exits 130, SIGTERM (what ``timeout`` and
batch schedulers send) one line and 143, with no temporary file left; the SIGTERM handler
belongs to the command line only (not installed on import, restored after, an ignored SIGTERM
left ignored)."""

import glob
import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

from orbits.plumbing import cli, files
from robustness_helpers import environment, fake_program, orbits_command, run_in_process
from robustness_helpers import warm  # noqa: F401  (autouse: the subprocesses find the cache)


def _processes_in_group(pgid):
    """Pids of the live processes (zombies excluded) whose process group is ``pgid``."""
    found = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat") as fh:
                stat = fh.read()
        except OSError:
            continue
        fields = stat.rsplit(")", 1)[1].split()
        if fields[0] != "Z" and int(fields[2]) == pgid:  # state, ppid, pgrp
            found.append(int(entry))
    return found


def _children(pid):
    return [p for p in _processes_in_group(os.getpgid(pid)) if p != pid]


def _wait_gone(pgid, seconds=5.0):
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        if not _processes_in_group(pgid):
            return []
        time.sleep(0.05)
    return _processes_in_group(pgid)


def _whole_csv(path):
    """A complete product file: provenance header, a newline at the end, every data row as
    long as the header row."""
    import csv

    text = open(path, encoding="utf-8").read()
    assert text.startswith("# l4orbits") and text.endswith("\n"), path
    rows = list(csv.reader(line for line in text.splitlines() if not line.startswith("#")))
    assert len(rows) >= 2 and all(len(r) == len(rows[0]) for r in rows), path


def _signal_when(proc, folder, sig, delay):
    """Send ``sig`` after ``delay`` seconds, or (delay None) as soon as a temporary file of a
    group write appears in ``folder`` (the write under way); True if the signal was sent
    before the process ended."""
    end = time.monotonic() + (60.0 if delay is None else delay)
    while time.monotonic() < end and proc.poll() is None:
        if delay is None and glob.glob(os.path.join(folder, ".tmp-*")):
            break
        time.sleep(0.001 if delay is None else 0.01)
    if proc.poll() is not None:
        return False
    proc.send_signal(sig)
    return True


def _data_run_signalled(folder, sig, delay):
    from orbits.products.data import FILES

    os.makedirs(folder, exist_ok=True)
    old = {}
    for name in FILES:  # the previous products: recognisable content
        old[name] = f"# previous {name}\nx\n1\n".encode()
        with open(os.path.join(folder, name), "wb") as fh:
            fh.write(old[name])
    proc = subprocess.Popen(orbits_command("data", "--quick", "--quiet", "--out", folder),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            env=environment(), start_new_session=True)
    sent = _signal_when(proc, folder, sig, delay)
    out, err = proc.communicate(timeout=120)
    replaced = 0
    for name in FILES:
        path = os.path.join(folder, name)
        data = open(path, "rb").read()
        if data != old[name]:
            _whole_csv(path)
            replaced += 1
    return (sent, proc.returncode, err.decode(), glob.glob(os.path.join(folder, ".tmp-*")),
            replaced == len(FILES))


def _interrupted(err):
    """stderr of an interrupted run: 'orbits: interrupted', after at most the one-line notice
    that numba compiles (a cold cache, as on a fresh install)."""
    lines = err.splitlines()
    return lines[-1:] == ["orbits: interrupted"] and len(lines) <= 2 and "Traceback" not in err \
        and all(line.startswith("orbits: compiling") for line in lines[:-1])


def _signal_a_group_write(script, tmp_path, sig, moment):
    """Run ``script`` (a group write of three 40 MB files into ``tmp_path`` over three old
    ones) and send ``sig`` when its first temporary file appears, ``moment`` seconds later if
    given: (old contents, new content, process, whether the signal was sent, stdout,
    stderr)."""
    old = {name: f"old {name}\n".encode() for name in ("a.csv", "b.csv", "c.csv")}
    for name, data in old.items():
        (tmp_path / name).write_bytes(data)
    proc = subprocess.Popen([sys.executable, "-c", script, str(tmp_path)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=environment())
    end = time.monotonic() + 30
    while not glob.glob(str(tmp_path / ".tmp-*")) and proc.poll() is None \
            and time.monotonic() < end:
        time.sleep(0.0005)
    if moment:
        time.sleep(moment)
    sent = proc.poll() is None
    if sent:
        proc.send_signal(sig)
    out, err = proc.communicate(timeout=60)
    return old, b"new\n" * (40 * 2**20 // 4), proc, sent, out, err


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGKILL], ids=["SIGINT", "SIGKILL"])
def test_signal_during_the_data_write_leaves_previous_files_whole(sig, tmp_path):
    """``orbits data --quick`` signalled the moment its group write starts (a temporary file
    appears): every product is its previous bytes or a whole new file; after SIGINT, exit 130,
    the one line 'interrupted' and no temporary file left (SIGKILL cannot clean up)."""
    sent, status, err, leftovers, _ = _data_run_signalled(str(tmp_path / "data"), sig, None)
    if sig == signal.SIGINT and sent:
        # the write of these small files can end between the last poll and the signal: then
        # the run finished (exit 0) with every file whole, which is as good
        assert status in (0, 130) and leftovers == [] and "Traceback" not in err
        assert status == 0 or _interrupted(err)
    elif sig == signal.SIGKILL and sent:
        assert status == -signal.SIGKILL


@pytest.mark.slow
# from 1 s on: a Ctrl-C in the interpreter's own start-up (the imports before the command's
# code runs, a few tenths of a second) is Python's KeyboardInterrupt, not the program's
@pytest.mark.parametrize("delay", [1.0, 1.5, 3.0, 4.5, 6.0])
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGKILL], ids=["SIGINT", "SIGKILL"])
def test_signal_at_any_moment_of_data_leaves_previous_files_whole(sig, delay, tmp_path):
    sent, status, err, leftovers, all_new = _data_run_signalled(str(tmp_path / "data"), sig,
                                                                delay)
    if sig == signal.SIGINT and sent:
        assert "Traceback" not in err and leftovers == []
        # a signal after the group write has replaced every product (the later delays can
        # outlast the whole run) finds the work done: exit 0, or, once the interpreter's
        # shutdown has reset the SIGINT handler, death by the signal (the shell's 130)
        if not (all_new and status in (0, -signal.SIGINT)):
            assert status == 130 and _interrupted(err)


GROUP_WRITE = textwrap.dedent("""
    import sys
    from orbits.plumbing.files import atomic_write_group
    folder = sys.argv[1]
    big = b"new\\n" * (40 * 2**20 // 4)  # 40 MB each: the write lasts long enough to hit
    atomic_write_group({f"{folder}/{name}": big for name in ("a.csv", "b.csv", "c.csv")})
""")


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGKILL], ids=["SIGINT", "SIGKILL"])
@pytest.mark.parametrize("moment", [None, 0.05])
def test_signal_during_a_group_write_keeps_every_file_whole(sig, moment, tmp_path):
    """A group write of three 40 MB files, signalled when its first temporary file appears
    or shortly after: each target is wholly old or wholly new; SIGINT removes every
    temporary file."""
    old, new, proc, sent, _, _ = _signal_a_group_write(GROUP_WRITE, tmp_path, sig, moment)
    for name, data in old.items():
        assert (tmp_path / name).read_bytes() in (data, new)
    if sig == signal.SIGINT:
        assert glob.glob(str(tmp_path / ".tmp-*")) == []
    assert sent or proc.returncode == 0


#: A run on two workers of about 5 s on this machine (780 cases, each corrected over periods
#: near 1400): the signal comes about 0.5 s after both workers have started.
CONVERGENCE = ("convergence", "--mass-ratio", "3e-6", "--family", "long", "--orders",
               ",".join(str(k) for k in range(5, 30, 2)), "--amplitudes",
               ",".join(f"{0.001 * k:.3f}" for k in range(1, 61)), "--correct", "--quiet",
               "--workers", "2")


def _start_convergence(tmp_path):
    proc = subprocess.Popen(orbits_command(*CONVERGENCE, "--csv", str(tmp_path / "c.csv")),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            env=environment(), start_new_session=True)
    end = time.monotonic() + 60  # until both workers run (and the resource tracker)
    while len(_children(proc.pid)) < 2 and proc.poll() is None and time.monotonic() < end:
        time.sleep(0.05)
    time.sleep(0.5)
    assert proc.poll() is None, proc.communicate()
    return proc


def test_sigkill_of_a_workers_run_leaves_no_process(tmp_path):
    """SIGKILL of ``orbits convergence --workers 2``: the pool workers and the resource
    tracker end too, within a few seconds (process group scanned in /proc)."""
    proc = _start_convergence(tmp_path)
    pgid = os.getpgid(proc.pid)
    assert len(_processes_in_group(pgid)) >= 3  # the run and its two workers
    proc.kill()
    proc.communicate(timeout=30)
    left = _wait_gone(pgid)
    for pid in left:  # do not leave them to other tests
        os.kill(pid, signal.SIGKILL)
    assert left == []
    assert not (tmp_path / "c.csv").exists()


def test_ctrl_c_of_a_workers_run_is_one_line_and_exit_130(tmp_path):
    """Ctrl-C reaches the whole foreground process group (the run and its workers): the run
    prints the one line 'orbits: interrupted', exits 130, and no worker prints a traceback
    or stays behind."""
    proc = _start_convergence(tmp_path)
    pgid = os.getpgid(proc.pid)
    os.killpg(pgid, signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    left = _wait_gone(pgid)
    for pid in left:
        os.kill(pid, signal.SIGKILL)
    assert proc.returncode == 130 and _interrupted(err.decode()), err.decode()
    assert out == b"" and left == []
    assert not (tmp_path / "c.csv").exists()



def test_sigterm_of_a_workers_run_is_one_line_and_exit_143(tmp_path):
    """SIGTERM to the whole process group (as ``timeout`` and batch schedulers send it): the
    run prints 'orbits: terminated' and exits 143; the workers end without a word and none
    stays behind; no CSV, no temporary file."""
    proc = _start_convergence(tmp_path)
    pgid = os.getpgid(proc.pid)
    os.killpg(pgid, signal.SIGTERM)
    out, err = proc.communicate(timeout=60)
    left = _wait_gone(pgid)
    for pid in left:
        os.kill(pid, signal.SIGKILL)
    assert (proc.returncode, err.decode()) == (143, "orbits: terminated\n")
    assert "Traceback" not in err.decode() and out == b"" and left == []
    assert os.listdir(tmp_path) == []

# ---- SIGTERM and SIGHUP: handled like Ctrl-C by the command line ----------------------------

def _signal_self(sig):
    def run(args):
        if not callable(signal.getsignal(sig)):  # the default action would end the tests
            return cli.Report({}, ["no handler"])
        os.kill(os.getpid(), sig)
        time.sleep(5)  # the handler raises at the next bytecode: never reached
        return cli.Report({}, ["not interrupted"])
    return run


@pytest.mark.parametrize("sig, status, line", [(signal.SIGTERM, 143, "terminated"),
                                               (signal.SIGHUP, 129, "hung up")])
def test_sigterm_and_sighup_are_one_line_and_128_plus_the_signal(sig, status, line):
    got = run_in_process(lambda argv: cli.main("prog", "d", fake_program(_signal_self(sig)),
                                               argv), ["go"])
    assert got[:3] == (status, "", f"prog: {line}\n") and got[3] < 2.0


def test_the_sigterm_handler_is_the_command_lines_only():
    """Importing the package installs nothing; main installs its handler for the run and
    restores the previous one after; an ignored SIGTERM (nohup, a scheduler's choice) stays
    ignored during the run."""
    import orbits  # noqa: F401
    assert signal.getsignal(signal.SIGTERM) is signal.SIG_DFL
    seen = []

    def run(args):
        seen.append(signal.getsignal(signal.SIGTERM))
        return cli.Report({}, ["done"])

    assert run_in_process(lambda a: cli.main("prog", "d", fake_program(run), a), ["go"])[0] == 0
    assert callable(seen[0]) and signal.getsignal(signal.SIGTERM) is signal.SIG_DFL
    previous = signal.signal(signal.SIGTERM, signal.SIG_IGN)
    try:
        assert run_in_process(lambda a: cli.main("prog", "d", fake_program(run), a),
                              ["go"])[0] == 0
        assert seen[1] is signal.SIG_IGN and signal.getsignal(signal.SIGTERM) is signal.SIG_IGN
    finally:
        signal.signal(signal.SIGTERM, previous)


def test_sigterm_in_the_middle_of_a_group_write_removes_every_temporary(tmp_path, monkeypatch):
    """SIGTERM arrives while the second temporary file is written: exit 143, the old files
    as they were, no temporary file."""
    paths = [tmp_path / name for name in ("a.csv", "b.csv", "c.csv")]
    for path in paths:
        path.write_text("old\n")
    real, calls = os.write, []

    def write(fd, data):
        calls.append(fd)
        if len(calls) == 2 and callable(signal.getsignal(signal.SIGTERM)):
            os.kill(os.getpid(), signal.SIGTERM)
        return real(fd, data)

    def run(args):
        monkeypatch.setattr(files.os, "write", write)
        files.atomic_write_group({path: "new\n" for path in paths})
        return cli.Report({}, ["written"])

    status, out, err, _ = run_in_process(
        lambda a: cli.main("prog", "d", fake_program(run), a), ["go"])
    monkeypatch.undo()
    assert (status, out, err) == (143, "", "prog: terminated\n") and len(calls) == 2
    assert sorted(os.listdir(tmp_path)) == ["a.csv", "b.csv", "c.csv"]
    assert [p.read_text() for p in paths] == ["old\n"] * 3


MAIN_GROUP_WRITE = textwrap.dedent("""
    import sys, types
    from orbits.plumbing import cli, files
    folder = sys.argv[1]

    def run(args):
        big = b"new\\n" * (40 * 2**20 // 4)  # 40 MB each: the write lasts long enough to hit
        files.atomic_write_group({f"{folder}/{n}": big for n in ("a.csv", "b.csv", "c.csv")})
        return cli.Report({}, ["written"])

    command = types.ModuleType("group_command")
    command.add_arguments, command.run = (lambda p: None), run
    sys.modules["group_command"] = command
    sys.exit(cli.main("prog", "d", {"go": cli.Command("group_command", "write")}, ["go"]))
""")


@pytest.mark.parametrize("moment", [None, 0.05])
def test_sigterm_during_a_group_write_of_the_command_line(moment, tmp_path):
    """SIGTERM from outside (as ``timeout`` sends it) while a command writes three 40 MB files:
    exit 143 with the one line, each file wholly old or wholly new, no ``.tmp-*`` left."""
    old, new, proc, sent, out, err = _signal_a_group_write(MAIN_GROUP_WRITE, tmp_path,
                                                           signal.SIGTERM, moment)
    contents = [(tmp_path / name).read_bytes() for name in old]
    assert all(c in (old[name], new) for c, name in zip(contents, old))
    assert glob.glob(str(tmp_path / ".tmp-*")) == []
    # a signal after the last rename finds the work done (exit 0, or the default action once
    # main has restored it)
    if not (all(c == new for c in contents) and proc.returncode in (0, -signal.SIGTERM)):
        assert sent and (proc.returncode, err) == (143, b"prog: terminated\n")


@pytest.mark.slow
def test_sigterm_during_a_large_csv_of_orbits_propagate(tmp_path):
    """``orbits propagate --samples 1000000 --csv`` (100 MB) signalled with SIGTERM as its
    temporary file appears: exit 143, 'orbits: terminated', the old CSV as it was, no
    temporary file."""
    path = tmp_path / "big.csv"
    path.write_text("old\n")
    proc = subprocess.Popen(orbits_command("propagate", "--state", "0.5", "0.8", "0", "0",
                                           "--time", "1", "--samples", "1000000",
                                           "--csv", str(path)),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=environment())
    sent = _signal_when(proc, str(tmp_path), signal.SIGTERM, None)
    out, err = proc.communicate(timeout=120)
    assert glob.glob(str(tmp_path / ".tmp-*")) == []
    if sent and path.read_text(encoding="utf-8")[:4] == "old\n":
        assert proc.returncode == 143 and err.decode().splitlines()[-1:] == ["orbits: terminated"]
        assert "Traceback" not in err.decode()
    else:  # the write ended between the last look and the signal: the new file whole
        _whole_csv(path)
