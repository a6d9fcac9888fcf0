"""Output files and directories of both programs: refused before any work when they cannot be
written or two options name one file, created when missing; links, devices and modes kept
through the commands; a failed write named by the user's path; stdout closed, full or a broken
pipe."""

import io
import os
import resource
import signal
import stat
import subprocess
import sys

import pytest

import linear_modes.cli
import orbits.cli
from robustness_helpers import environment, orbits_command, run_in_process
from robustness_helpers import warm  # noqa: F401  (autouse: the kernels loaded once)


@pytest.mark.parametrize("path", ["a.csv/", "bad\x00name.csv"])
def test_output_paths_refused_before_the_work(path, tmp_path, monkeypatch):
    """A path that names a directory ('a.csv/') or holds a NUL byte is an input error, before
    any work: not a failure after the integration about an internal temporary file, nor a
    'numerical failure'."""
    monkeypatch.chdir(tmp_path)
    status, out, err, _ = run_in_process(orbits.cli.main, [
        "propagate", "--state", "0.5", "0.8", "0", "0", "--time", "1", "--samples", "3",
        "--csv", path])
    assert status == 2 and "--csv" in err and ".tmp-" not in err
    assert os.listdir(tmp_path) == []


def test_missing_out_directory_is_created_by_both_programs(tmp_path, monkeypatch):
    """``orbits data`` and ``linear-modes paper-tables`` treat a missing --out the same way:
    both create it (nested), before the work (the data products are stubbed: the check is of
    the directory handling, not of the products)."""
    import orbits.products.data

    def fake(out_dir, quick, command, executor=None, progress=None):
        return tuple(str(p) for p in [os.path.join(out_dir, n) for n in orbits.products.data.FILES])

    monkeypatch.setattr(orbits.products.data, "generate_data", fake)
    for main, command, folder in ((orbits.cli.main, "data", tmp_path / "a" / "b"),
                                  (linear_modes.cli.main, "paper-tables", tmp_path / "c" / "d")):
        status, out, err, _ = run_in_process(main, [command, "--out", str(folder), "--json"])
        assert status == 0 and folder.is_dir(), err
    assert sorted(os.listdir(tmp_path / "c" / "d")) == ["paper_table1.csv", "paper_table3.csv"]


@pytest.mark.parametrize("main, command, name", [
    (orbits.cli.main, "data", "earth-moon_long_family.csv"),
    (linear_modes.cli.main, "paper-tables", "paper_table3.csv")])
def test_a_directory_in_place_of_a_product_is_refused_first(main, command, name, tmp_path):
    (tmp_path / name).mkdir()
    status, out, err, seconds = run_in_process(main, [command, "--out", str(tmp_path)])
    assert status == 2 and name in err and "--out" in err and seconds < 2.0


# ---- the output layer through the commands (see test_output_layer.py for the layer) --------

L4 = ["l4", "--order", "3", "--samples", "10"]


@pytest.mark.parametrize("argv, flags", [
    (L4 + ["--csv", "same.png", "--plot", "same.png"], "--csv and --plot"),
    (L4 + ["--csv", "a.png", "--plot", "./a.png"], "--csv and --plot"),
    (["family", "--family", "vertical", "--count", "2", "--csv", "x.csv",
      "--bifurcations", "sub/../x.csv"], "--csv and --bifurcations"),
])
def test_two_outputs_of_one_file_are_refused_before_the_work(argv, flags, tmp_path,
                                                              monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "sub").mkdir()
    status, out, err, seconds = run_in_process(orbits.cli.main, argv)
    assert status == 2 and err.startswith(f"orbits: error: {flags} name the same file")
    assert err.count("\n") == 1 and out == "" and os.listdir(tmp_path) == ["sub"]
    assert seconds < 2.0


def test_outputs_through_links_keep_the_links(tmp_path, monkeypatch):
    """--csv a symlink to a file, --plot a hard link: after the run the symlink is a link to
    the new CSV, and both names of the figure hold the new PNG."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "t.csv").write_text("old\n")
    os.symlink("t.csv", "l.csv")
    (tmp_path / "f.png").write_text("old\n")
    os.link("f.png", "g.png")
    status, out, err, _ = run_in_process(orbits.cli.main, L4 + ["--csv", "l.csv",
                                                                "--plot", "f.png"])
    assert status == 0, err
    assert os.readlink("l.csv") == "t.csv" and (tmp_path / "t.csv").read_text().startswith("# ")
    assert (tmp_path / "g.png").read_bytes()[:4] == b"\x89PNG"
    assert os.stat("f.png").st_ino == os.stat("g.png").st_ino


def test_a_write_protected_output_is_refused_before_the_work(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "r.csv").write_text("keep\n")
    os.chmod(tmp_path / "r.csv", 0o444)
    status, out, err, seconds = run_in_process(orbits.cli.main, L4 + ["--csv", "r.csv"])
    assert (status, err) == (2, "orbits: error: --csv: cannot write 'r.csv': the file is "
                                "write-protected\n")
    assert (tmp_path / "r.csv").read_text() == "keep\n" and seconds < 2.0


def test_a_full_device_as_csv_is_exit_1_naming_it(tmp_path):
    from test_output_layer import device

    full = device(str(tmp_path), "full", 7)
    status, out, err, _ = run_in_process(orbits.cli.main, L4 + ["--csv", full])
    assert status == 1 and out == ""
    assert err.splitlines()[-1] == f"orbits: error: cannot write {full!r}: No space left on device"
    assert stat.S_ISCHR(os.lstat(full).st_mode)


def _limit_file_size():
    """In the child: files may not grow past 4 kB (EFBIG instead of the SIGXFSZ that would
    kill it), a full disk the kernel makes for one process."""
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    resource.setrlimit(resource.RLIMIT_FSIZE, (4096, 4096))


def test_a_real_write_failure_names_the_users_path(tmp_path):
    """A write the kernel refuses part-way (RLIMIT_FSIZE) during the atomic write of a 50 kB
    figure: exit 1, one line naming 'diagram.png' as given, the old file whole, no temporary
    file.  (``linear-modes campbell``: no numba, whose cache writes the limit would hit.)"""
    (tmp_path / "diagram.png").write_text("old\n")
    done = subprocess.run(
        [sys.executable, "-c", "import sys; from linear_modes.cli import main; sys.exit(main())",
         "campbell", "--mass", "10", "--jt", "0.8", "--jp", "0.3", "--d11", "1e5", "--d12",
         "2e3", "--d22", "5e3", "--max-speed", "150", "--points", "3", "--plot", "diagram.png"],
        cwd=tmp_path, capture_output=True, text=True, env=environment(),
        preexec_fn=_limit_file_size, timeout=120)
    assert done.returncode == 1, done.stderr
    assert done.stderr.splitlines()[-1] == ("linear-modes: error: cannot write 'diagram.png': "
                                            "File too large")
    assert os.listdir(tmp_path) == ["diagram.png"]
    assert (tmp_path / "diagram.png").read_text() == "old\n"


# ---- stdout: closed, full, a broken pipe ------------------------------------------------------

def test_a_closed_stdout_is_refused_before_the_work(tmp_path):
    """``orbits l4 ... >&-``: one line on stderr and exit 1 before any work (the CSV is not
    written either: the run would end with its report lost)."""
    done = subprocess.run(orbits_command(*L4, "--csv", "t.csv"), cwd=tmp_path,
                          stdout=None, stderr=subprocess.PIPE, text=True, env=environment(),
                          preexec_fn=lambda: os.close(1), timeout=120)
    assert (done.returncode, done.stderr) == (
        1, "orbits: error: cannot write the report to stdout: stdout is closed\n")
    assert os.listdir(tmp_path) == []


def _systems_to(stream, monkeypatch):
    monkeypatch.setattr(sys, "stdout", stream)
    err = io.StringIO()
    monkeypatch.setattr(sys, "stderr", err)
    status = orbits.cli.main(["systems"])
    monkeypatch.undo()
    return status, err.getvalue()


def test_stdout_none_is_exit_1(monkeypatch):
    assert _systems_to(None, monkeypatch) == (
        1, "orbits: error: cannot write the report to stdout: stdout is closed\n")


def test_a_full_stdout_is_exit_1(monkeypatch):
    with open("/dev/full", "w") as full:
        status, err = _systems_to(full, monkeypatch)
    assert (status, err) == (
        1, "orbits: error: cannot write the report to stdout: No space left on device\n")


def test_a_bad_stdout_descriptor_is_exit_1(monkeypatch):
    r, w = os.pipe()
    high = os.dup2(w, 987)  # far above the descriptors the run opens, so never reused
    for fd in (r, w):
        os.close(fd)
    stream = os.fdopen(high, "w")
    os.close(high)  # the descriptor closed under the stream: EBADF at the flush
    status, err = _systems_to(stream, monkeypatch)
    assert (status, err) == (
        1, "orbits: error: cannot write the report to stdout: Bad file descriptor\n")
    try:
        stream.close()
    except OSError:
        pass


def test_a_broken_pipe_is_quiet_and_exit_141(monkeypatch):
    """The reader gone (``| head`` after its lines): no message, no traceback, status 141 (a
    shell's status for a tool killed by SIGPIPE, so that ``set -o pipefail`` sees the cut)."""
    r, w = os.pipe()
    os.close(r)
    stream = os.fdopen(w, "w")
    status, err = _systems_to(stream, monkeypatch)
    assert (status, err) == (141, "")
    stream.close()  # /dev/null by now: no second failure


def test_a_broken_pipe_in_a_real_pipeline(tmp_path):
    """``orbits systems --json`` into a pipe whose reader has closed: exit 141 and an empty
    stderr (the interpreter's own flush at exit has nothing left to fail on)."""
    r, w = os.pipe()
    os.close(r)
    try:
        done = subprocess.run(orbits_command("systems", "--json"), stdout=w,
                              stderr=subprocess.PIPE, text=True, env=environment(), timeout=60)
    finally:
        os.close(w)
    assert (done.returncode, done.stderr) == (141, "")
