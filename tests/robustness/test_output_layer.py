"""The output layer (:mod:`orbits.plumbing.files`, :func:`orbits.plumbing.cli.check_outputs`):
the outputs of one command checked together (one file under two spellings refused), special
files and links written into rather than replaced, regular files replaced atomically with their
mode kept, and every failure naming the path as the user gave it.  No kernel runs here: the
command-line cases are in test_file_outputs.py."""

import errno
import glob
import os
import socket
import stat
import subprocess
import sys
import tempfile
import textwrap
import threading

import pytest
from hypothesis import given
from hypothesis import strategies as st

from orbits.plumbing import cli, files
from orbits.plumbing.errors import InputError
from robustness_helpers import FAST, environment, identity

ROOT = os.geteuid() == 0


def device(folder, name, minor):
    """A character device of the memory driver (major 1: minor 3 is null, 7 is full) made in
    ``folder``; as a user who may not make one, the system's.  As root a test never touches
    the system's node: a regression there would replace /dev/null for the whole machine."""
    path = os.path.join(folder, name)
    try:
        os.mknod(path, stat.S_IFCHR | 0o666, os.makedev(1, minor))
        return path
    except OSError:
        if ROOT:
            pytest.skip("no device node can be made here (needs CAP_MKNOD)")
        return f"/dev/{name}"


def leftovers(*folders):
    return [p for folder in folders for p in glob.glob(os.path.join(folder, ".tmp-*"))]


# ---- class 1: two outputs, one file ---------------------------------------------------------

@pytest.mark.parametrize("second", ["a.png", "./a.png", "sub/../a.png", "{abs}", "link.png",
                                    "hard.png"])
def test_one_existing_file_under_two_options_is_refused(second, tmp_path, monkeypatch):
    """However the second option spells the file (a symlink, a hard link, '..'), the check
    refuses it naming both options, and writes nothing."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "a.png").write_text("old\n")
    (tmp_path / "sub").mkdir()
    os.symlink("a.png", "link.png")
    os.link("a.png", "hard.png")
    second = second.format(abs=tmp_path / "a.png")
    with pytest.raises(InputError) as info:
        cli.check_outputs(csv="a.png", plot=second)
    message = str(info.value)
    assert message.startswith("--csv and --plot name the same file") and repr(second) in message
    assert (tmp_path / "a.png").read_text() == "old\n"


@pytest.mark.parametrize("second", ["./new.png", "dangling.png"])
def test_one_new_file_under_two_options_is_refused(second, tmp_path, monkeypatch):
    """A file that does not exist yet is identified by its resolved path: './new.png' and a
    dangling symlink to 'new.png' are 'new.png'."""
    monkeypatch.chdir(tmp_path)
    os.symlink("new.png", "dangling.png")
    with pytest.raises(InputError, match="--csv and --bifurcations name the same file"):
        cli.check_outputs(csv="new.png", bifurcations=second)
    assert sorted(os.listdir(tmp_path)) == ["dangling.png"]


def test_a_group_write_refuses_one_file_twice(tmp_path, monkeypatch):
    """The write layer itself (a library caller that skipped the check) refuses two paths of
    one file, before writing anything."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "a.csv").write_text("old\n")
    with pytest.raises(InputError, match="'a.csv' and './a.csv' are the same file"):
        files.atomic_write_group({"a.csv": "csv\n", "./a.csv": b"\x89PNG"})
    assert os.listdir(tmp_path) == ["a.csv"] and (tmp_path / "a.csv").read_text() == "old\n"


def test_hard_linked_products_in_an_out_directory_are_refused(tmp_path):
    (tmp_path / "one.csv").write_text("x\n")
    os.link(tmp_path / "one.csv", tmp_path / "two.csv")
    with pytest.raises(InputError, match="'one.csv' and 'two.csv' are one file"):
        cli.check_out_files(str(tmp_path), ["one.csv", "two.csv"])
    assert cli.check_out_files(str(tmp_path), ["one.csv", "three.csv"]) == [
        os.path.join(tmp_path, "one.csv"), os.path.join(tmp_path, "three.csv")]


#: The files of the fuzz below: existing, new, hard-linked and a FIFO.
BASES = ("r0.png", "n1.png", "h2.png", "f3.png")


def _spell(base, how, folder):
    """One of the ways to name ``base`` in ``folder`` (relative to it)."""
    return {0: base, 1: f"./{base}", 2: f"d/../{base}", 3: os.path.join(folder, base),
            4: f"s-{base}", 5: f"o-{base}" if base.startswith("h") else base}[how]


@FAST
@given(st.lists(st.one_of(st.none(), st.tuples(st.integers(0, len(BASES) - 1),
                                               st.integers(0, 5))), min_size=3, max_size=3))
def test_fuzz_outputs_are_refused_exactly_when_two_are_one_file(choice):
    """Three options, each given one of four files (existing, new, hard-linked, a FIFO) under
    one of six spellings: refused exactly when two options name the same file, and then
    naming both options; accepted otherwise."""
    options = ("csv", "plot", "bifurcations")
    with tempfile.TemporaryDirectory() as folder:
        os.mkdir(os.path.join(folder, "d"))
        open(os.path.join(folder, "r0.png"), "w").close()
        open(os.path.join(folder, "h2.png"), "w").close()
        os.link(os.path.join(folder, "h2.png"), os.path.join(folder, "o-h2.png"))
        os.mkfifo(os.path.join(folder, "f3.png"))
        for base in BASES:
            os.symlink(base, os.path.join(folder, f"s-{base}"))
        given_paths = {opt: None if c is None else os.path.join(folder, "d", "..",
                                                                 _spell(BASES[c[0]], c[1], folder))
                       for opt, c in zip(options, choice)}
        bases = [c[0] for c in choice if c is not None]
        if len(set(bases)) < len(bases):
            with pytest.raises(InputError) as info:
                cli.check_outputs(**given_paths)
            first, second = [f"--{o}" for o, c in zip(options, choice) if c is not None
                             and bases.count(c[0]) > 1][:2]
            assert str(info.value).startswith(f"{first} and {second} name the same file")
        else:
            found = cli.check_outputs(**given_paths)
            assert sorted(found) == sorted(f"--{o}" for o, p in given_paths.items() if p)
        assert sorted(os.listdir(folder)) == sorted(
            ["d", "r0.png", "h2.png", "o-h2.png", "f3.png"] + [f"s-{b}" for b in BASES])


# ---- class 2: special files, links and modes --------------------------------------------------

def test_a_fifo_is_written_into(tmp_path):
    fifo = str(tmp_path / "f.csv")
    os.mkfifo(fifo)
    got = []
    reader = threading.Thread(target=lambda: got.append(open(fifo, "rb").read()), daemon=True)
    reader.start()
    files.atomic_write_text(fifo, "a,b\n1,2\n")
    reader.join(10)
    assert got == [b"a,b\n1,2\n"]
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode) and os.listdir(tmp_path) == ["f.csv"]


def test_a_character_device_is_written_into_not_replaced(tmp_path):
    null = device(str(tmp_path), "null", 3)
    before = identity(null)
    assert files.atomic_write_group({null: "csv\n"}) == (null,)
    assert identity(null) == before and stat.S_ISCHR(os.lstat(null).st_mode)
    assert leftovers(os.path.dirname(null)) == []


def test_a_full_device_fails_naming_the_path(tmp_path):
    """Writing into /dev/full gives ENOSPC: the error names the path (not an internal
    temporary file, not ''), and the regular file of the same group stays old."""
    full = device(str(tmp_path), "full", 7)
    other = tmp_path / "a.csv"
    other.write_text("old\n")
    with pytest.raises(files.OutputError) as info:
        files.atomic_write_group({str(other): "new\n", full: "csv\n"})
    assert info.value.errno == errno.ENOSPC and info.value.filename == full
    assert str(info.value) == f"cannot write {full!r}: No space left on device"
    assert other.read_text() == "old\n" and leftovers(str(tmp_path)) == []
    assert stat.S_ISCHR(os.lstat(full).st_mode)


@pytest.mark.skipif(not os.path.isdir("/proc/self/fd"), reason="needs /proc/self/fd (Linux)")
def test_a_symlink_to_a_descriptor_is_written_through(tmp_path):
    """A link to /proc/self/fd/N (a pipe here) is the stream, not a name to replace."""
    r, w = os.pipe()
    link = tmp_path / "out.csv"
    os.symlink(f"/proc/self/fd/{w}", link)
    try:
        files.atomic_write_text(link, "a,b\n")
    finally:
        os.close(w)
    assert os.read(r, 100) == b"a,b\n"
    os.close(r)
    assert os.readlink(link) == f"/proc/self/fd/{w}" and os.listdir(tmp_path) == ["out.csv"]


STDOUT_LINK = textwrap.dedent("""
    import os, sys
    from orbits.plumbing.files import atomic_write_text
    os.symlink("/proc/self/fd/1", sys.argv[1])
    print("report", flush=True)
    atomic_write_text(sys.argv[1], "a,b\\n")
    print("after")
""")


@pytest.mark.skipif(not os.path.isdir("/proc/self/fd"), reason="needs /proc/self/fd (Linux)")
def test_an_output_that_is_stdout_goes_after_what_was_printed(tmp_path):
    """stdout redirected to a file and an output linked to /proc/self/fd/1: the CSV follows
    the printed lines in that file (a rename would detach the file stdout still writes to,
    and reopening it would write over the report)."""
    out = tmp_path / "out.txt"
    with open(out, "wb") as fh:
        subprocess.run([sys.executable, "-c", STDOUT_LINK, str(tmp_path / "link.csv")],
                       stdout=fh, check=True, env=environment(), timeout=60)
    assert out.read_text() == "report\na,b\nafter\n"
    assert sorted(os.listdir(tmp_path)) == ["link.csv", "out.txt"]


def test_a_symlink_stays_a_link_and_its_target_is_replaced(tmp_path):
    """A link into another directory: the target is replaced atomically (its temporary file
    beside it), keeps its mode, and the link still points at it."""
    (tmp_path / "data").mkdir()
    (tmp_path / "work").mkdir()
    target = tmp_path / "data" / "t.csv"
    target.write_text("old\n")
    os.chmod(target, 0o640)
    link = tmp_path / "work" / "l.csv"
    os.symlink(target, link)
    files.atomic_write_text(link, "new\n")
    assert os.readlink(link) == str(target) and target.read_text() == "new\n"
    assert stat.S_IMODE(os.stat(target).st_mode) == 0o640
    assert leftovers(str(tmp_path / "data"), str(tmp_path / "work")) == []


def test_a_hard_linked_file_is_rewritten_in_place(tmp_path):
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    a.write_text("old content, longer than the new\n")
    os.link(a, b)
    files.atomic_write_text(a, "new\n")
    assert b.read_text() == "new\n" and os.stat(a).st_ino == os.stat(b).st_ino
    assert os.stat(a).st_nlink == 2
    files.atomic_write_text(b, "newer, and longer than before\n")
    assert a.read_text() == "newer, and longer than before\n" and leftovers(str(tmp_path)) == []


def test_a_full_disk_leaves_a_hard_linked_file_as_it_was(tmp_path, monkeypatch):
    """The space beyond the old end is reserved before the old content is overwritten: a
    full disk then leaves the file (under both names) as it was."""
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    a.write_text("old\n")
    os.link(a, b)

    def full(fd, offset, length):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(files.os, "posix_fallocate", full)
    with pytest.raises(files.OutputError, match=r"cannot write '.*b\.csv': No space left"):
        files.atomic_write_text(b, "new and longer\n")
    assert a.read_text() == "old\n" and b.read_text() == "old\n"


@pytest.mark.parametrize("mode", [0o600, 0o640, 0o664, 0o604])
def test_a_replaced_file_keeps_its_mode(mode, tmp_path):
    path = tmp_path / "a.csv"
    path.write_text("old\n")
    os.chmod(path, mode)
    files.atomic_write_text(path, "new\n")
    assert stat.S_IMODE(os.stat(path).st_mode) == mode and path.read_text() == "new\n"


@pytest.mark.skipif(not ROOT, reason="only root may give a file to another owner")
def test_root_replacing_a_users_file_keeps_its_owner(tmp_path):
    path = tmp_path / "a.csv"
    path.write_text("old\n")
    os.chown(path, 12345, 23456)
    files.atomic_write_text(path, "new\n")
    st = os.stat(path)
    assert (st.st_uid, st.st_gid) == (12345, 23456) and path.read_text() == "new\n"


def test_a_write_protected_file_is_refused_even_for_root(tmp_path, monkeypatch):
    """No write bit for anyone: refused before the work (the check) and by the write itself,
    for root too (who could write it)."""
    monkeypatch.chdir(tmp_path)
    path = tmp_path / "r.csv"
    path.write_text("keep\n")
    os.chmod(path, 0o444)
    with pytest.raises(InputError, match=r"^--csv: cannot write 'r.csv': the file is "
                                         "write-protected$"):
        cli.check_outputs(csv="r.csv")
    with pytest.raises(files.OutputError, match="cannot write 'r.csv': the file is write-prot"):
        files.atomic_write_text("r.csv", "new\n")
    assert path.read_text() == "keep\n" and os.listdir(tmp_path) == ["r.csv"]


def test_sockets_are_refused(tmp_path):
    path = str(tmp_path / "s.csv")
    sock = socket.socket(socket.AF_UNIX)
    try:
        sock.bind(path)
        with pytest.raises(InputError, match="--csv: cannot write .*: it is a socket"):
            cli.check_outputs(csv=path)
    finally:
        sock.close()


def test_a_special_file_needs_no_writable_directory(tmp_path):
    """Written in place, a FIFO or device needs only to be writable itself (as /dev/null in
    /dev): its directory is not where anything is created."""
    os.mkfifo(tmp_path / "f.csv")
    os.chmod(tmp_path, 0o555)
    try:
        found = cli.check_outputs(csv=tmp_path / "f.csv", plot=os.devnull)
    finally:
        os.chmod(tmp_path, 0o755)
    assert found["--csv"].how == "in-place" and found["--plot"].how in ("in-place", "descriptor")


def test_a_failed_write_names_the_users_path(tmp_path, monkeypatch):
    """A write failure with no file name of its own (a full disk under a temporary file) is
    reported on the path as given, and leaves the old file and no temporary file."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "x.csv").write_text("old\n")

    def full(fd, data):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(files.os, "write", full)
    with pytest.raises(files.OutputError) as info:
        files.atomic_write_group({"x.csv": "new\n"})
    assert (info.value.filename, info.value.errno) == ("x.csv", errno.ENOSPC)
    assert str(info.value) == "cannot write 'x.csv': No space left on device"
    monkeypatch.undo()
    assert os.listdir(tmp_path) == ["x.csv"] and (tmp_path / "x.csv").read_text() == "old\n"
