"""A file system that refuses a write is the user's environment: exit 2, one line naming the output
file, nothing left behind (issue 28, item 2).

OCCT's BREP, STL and glTF writers and rhino3dm's return False instead of a reason; the build asks
the file system (``cyclidic_cad.atomic.writer_error``).  A file-size limit (``RLIMIT_FSIZE``,
which needs no privileges) makes any write past it fail with EFBIG; where the tests run as root
and may mount, a 2 MB tmpfs gives the campaign's own "no space left on device".
"""
import os
import resource
import subprocess
import sys

import pytest

from cyclidic_cad.atomic import writer_error

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def _build(out, fmt, limit=None, panels=("--panels", "none")):
    def small_files():
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, resource.RLIM_INFINITY))
    env = dict(os.environ, PYTHONPATH=ROOT + os.pathsep + os.environ.get("PYTHONPATH", ""))
    return subprocess.run([sys.executable, "-m", "cyclidic_cad.cli", "build", "marignane_hangar", "--out", str(out),
                           "--format", fmt, "--no-step-check", *panels], env=env, cwd=ROOT, capture_output=True,
                          text=True, timeout=600, preexec_fn=small_files if limit else None)


def _left(out):
    return sorted(os.listdir(out)) if os.path.exists(out) else []


@pytest.mark.parametrize("fmt", ["brep", "stl", "step", "3dm"])
def test_a_file_too_large_for_the_limit_is_exit_2_naming_the_output(tmp_path, fmt):
    if fmt == "3dm":
        pytest.importorskip("rhino3dm")
    out = tmp_path / "out"
    r = _build(out, fmt, limit=100_000)   # each of these files is larger
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2, r.stderr
    assert len(lines) == 1 and "internal error" not in lines[0], r.stderr
    assert f"{out}/marignane_hangar.{fmt}: File too large; nothing was written" in lines[0], lines[0]
    assert _left(out) == [], _left(out)


def test_the_writer_error_names_the_target_and_undoes_its_probe(tmp_path):
    """In a process whose files may not grow past 1 kB, a writer that stopped at 512 bytes gets
    the file system's EFBIG under the target's name; the probe is truncated away again."""
    code = ("import os, resource, sys\n"
            "from cyclidic_cad.atomic import writer_error\n"
            "resource.setrlimit(resource.RLIMIT_FSIZE, (1024, resource.RLIM_INFINITY))\n"
            f"part = {str(tmp_path / '.x.part')!r}\n"
            "open(part, 'wb').write(b'a' * 512)\n"
            "e = writer_error('x.brep', 'OCCT', part)\n"
            "print(e.errno, e.filename, os.path.getsize(part))\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60,
                       env=dict(os.environ, PYTHONPATH=ROOT))
    assert r.returncode == 0, r.stderr
    import errno
    assert r.stdout.split() == [str(errno.EFBIG), "x.brep", "512"]


def test_a_writer_that_fails_with_room_to_spare_is_its_own_failure(tmp_path):
    """With the disk not full, the writer's failure stays an internal error (not blamed on the
    user), and nothing of the probe is left."""
    e = writer_error(tmp_path / "a.brep", "OCCT")
    assert e.errno is None and "OCCT could not write" in str(e)
    assert os.listdir(tmp_path) == []


def _mount_tmpfs(path):
    path.mkdir()
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=2m", "tmpfs", str(path)], capture_output=True)
    return r.returncode == 0


def test_the_campaigns_full_disk_is_exit_2_with_nothing_left(tmp_path):
    """The campaign's reproduction: every format into a 2 MB tmpfs (root and mount needed)."""
    disk = tmp_path / "disk"
    if os.geteuid() != 0 or not _mount_tmpfs(disk):
        pytest.skip("needs root and mount to make a small tmpfs")
    try:
        out = disk / "o"
        r = _build(out, "step,png,stl,glb,csv,brep", panels=())
        lines = r.stderr.strip().splitlines()
        assert r.returncode == 2, r.stderr
        assert len(lines) == 1 and "internal error" not in lines[0], r.stderr
        assert "nothing was written" in lines[0] and str(out) in lines[0], lines[0]
        assert _left(out) == [] and _left(disk) in ([], ["o"]), (_left(disk), _left(out))
    finally:
        subprocess.run(["umount", str(disk)], capture_output=True)
