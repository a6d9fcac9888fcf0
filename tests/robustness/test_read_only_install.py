"""A read-only install: the package on a read-only mount with no writable home or cache
directory imports, says where numba caches instead, and runs."""

import os
import shutil
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import orbits
from robustness_helpers import environment, strict_json


READ_ONLY_MOUNT = shutil.which("unshare") is not None and shutil.which("mount") is not None


def _read_only_install(tmp_path, code):
    """Run ``code`` with the package copied to a directory bind-mounted read-only (in a
    private mount namespace, ``unshare -m``: nothing outside the subprocess sees the mount),
    HOME and XDG_CACHE_HOME unwritable (/proc/nonexistent), NUMBA_CACHE_DIR unset."""
    root = os.path.dirname(os.path.dirname(os.path.abspath(orbits.__file__)))
    pkg = tmp_path / "pkg"
    for name in ("orbits", "linear_modes"):
        shutil.copytree(os.path.join(root, name), pkg / name,
                        ignore=shutil.ignore_patterns("__pycache__"))
    (tmp_path / "tmp").mkdir()
    # python -S: no site, so the editable install's path hook does not point back at this
    # tree; the dependencies come from site-packages on PYTHONPATH, after the copy
    site_packages = os.path.dirname(os.path.dirname(np.__file__))
    env = environment(HOME="/proc/nonexistent", XDG_CACHE_HOME="/proc/nonexistent",
                       PYTHONPATH=f"{pkg}{os.pathsep}{site_packages}",
                       TMPDIR=str(tmp_path / "tmp"), PYTHONDONTWRITEBYTECODE="1")
    env.pop("NUMBA_CACHE_DIR", None)
    script = (f"mount --bind -o ro {pkg} {pkg} && touch {pkg}/x 2>/dev/null && exit 9; "
              f'exec "{sys.executable}" -S -c "$0"')
    return subprocess.run(["unshare", "-m", "sh", "-c", script, code], capture_output=True,
                          text=True, env=env, timeout=600, cwd=tmp_path)  # not this tree


READ_ONLY_IMPORTS = textwrap.dedent("""
    import orbits, orbits.integrate, orbits.series.models, orbits.series.lindstedt, orbits.series.trivariate
    import orbits.series.relations, orbits.cli.l4, orbits.cli.propagate
    print(orbits.__file__)
    from orbits.cli import main
    raise SystemExit(main(["systems", "--json"]))
""")


@pytest.mark.skipif(not READ_ONLY_MOUNT, reason="needs unshare and mount")
def test_read_only_install_imports_and_runs(tmp_path):
    """The package on a read-only bind mount with no writable HOME: every numba module
    imports (numba's cache decorator raises "no locator available" at import when it finds
    no writable cache directory, so the package must provide one), one line on stderr names
    the fallback cache directory, and a command succeeds."""
    res = _read_only_install(tmp_path, "import sys\n" + READ_ONLY_IMPORTS)
    assert res.returncode == 0, res.stderr
    assert res.stdout.splitlines()[0].startswith(str(tmp_path / "pkg"))
    strict_json(res.stdout.splitlines()[1])
    lines = res.stderr.splitlines()
    assert len(lines) == 1 and "not writable; numba caches compiled kernels in" in lines[0]
    assert str(tmp_path / "tmp") in lines[0]


@pytest.mark.slow
@pytest.mark.skipif(not READ_ONLY_MOUNT, reason="needs unshare and mount")
def test_read_only_install_propagates(tmp_path):
    """The same, with the integrator compiled into the fallback cache (a cold compile, hence
    slow)."""
    res = _read_only_install(tmp_path, textwrap.dedent("""
        from orbits.cli import main
        raise SystemExit(main(["propagate", "--state", "0.5", "0.8", "0", "0", "--time", "1",
                               "--json"]))
    """))
    assert res.returncode == 0, res.stderr
    assert strict_json(res.stdout)["time"] == 1.0
