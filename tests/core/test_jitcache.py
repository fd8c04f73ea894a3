"""numba's cache purged when a compiled source changes (pncag_fdm.core.jitcache)."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap

from pncag_fdm.core import jitcache


def _package(root):
    pkg = root / "pkg"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "sub" / "__init__.py").write_text("")
    (pkg / "kernel.py").write_text("from numba import njit\nfrom .sub.helper import twice\n")
    (pkg / "sub" / "helper.py").write_text("from ..consts import K\n\ndef twice(x):\n    return 2 * x\n")
    (pkg / "consts.py").write_text("K = 1.0\n")
    (pkg / "cli.py").write_text("import argparse\n")
    return pkg


def _cached(pkg):
    cache = pkg / "__pycache__"
    cache.mkdir(exist_ok=True)
    files = [cache / "kernel.f-3.py311.nbi", cache / "kernel.f-3.py311.1.nbc"]
    for f in files:
        f.write_bytes(b"x")
    return files


def test_the_compiled_sources_are_the_numba_modules_and_what_they_import_transitively(tmp_path):
    pkg = _package(tmp_path)
    names = {p.relative_to(pkg).as_posix() for p in jitcache.compiled_sources(pkg)}
    assert names == {"kernel.py", "sub/helper.py", "consts.py"}  # not cli.py, nor the __init__s


def test_the_cache_is_purged_only_when_a_compiled_source_changes(tmp_path, monkeypatch):
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    pkg = _package(tmp_path)
    files = _cached(pkg)
    assert jitcache.purge_stale(pkg) is True  # no hash recorded yet: purged, then recorded
    assert not any(f.exists() for f in files)
    files = _cached(pkg)
    assert jitcache.purge_stale(pkg) is False and all(f.exists() for f in files)
    (pkg / "cli.py").write_text("import argparse  # edited\n")  # not a compiled source
    assert jitcache.purge_stale(pkg) is False and all(f.exists() for f in files)
    (pkg / "consts.py").write_text("K = 2.0\n")  # a constant a compiled function may have frozen
    assert jitcache.purge_stale(pkg) is True and not any(f.exists() for f in files)
    # numba's cache elsewhere is left to its owner
    files = _cached(pkg)
    (pkg / "consts.py").write_text("K = 3.0\n")
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "elsewhere"))
    assert jitcache.purge_stale(pkg) is False and all(f.exists() for f in files)


def test_a_cached_caller_sees_its_edited_callee_from_another_module(tmp_path):
    """The failure the module exists for, with numba itself: a cached function calling a compiled function
    of another file; the callee edited (with the caller's file untouched), the caller must follow."""
    pkg = tmp_path / "jitpkg"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "callee.py").write_text("from numba import njit\n\n@njit(cache=True)\ndef f(x):\n    return x + 1.0\n")
    (pkg / "caller.py").write_text(
        "from numba import njit\nfrom .callee import f\n\n@njit(cache=True)\ndef g(x):\n    return f(x) * 10.0\n"
    )
    script = textwrap.dedent(
        f"""
        import sys
        from pathlib import Path
        sys.path.insert(0, {str(tmp_path)!r})
        from pncag_fdm.core.jitcache import purge_stale
        if sys.argv[1] == "guarded":
            purge_stale(Path({str(pkg)!r}))
        from jitpkg.caller import g
        print(g(1.0))
        """
    )
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}

    def g_of_one(mode):
        out = subprocess.run([sys.executable, "-c", script, mode], capture_output=True, text=True, env=env, check=True)
        return float(out.stdout.strip())

    assert g_of_one("guarded") == 20.0
    stat = (pkg / "caller.py").stat()
    (pkg / "callee.py").write_text("from numba import njit\n\n@njit(cache=True)\ndef f(x):\n    return x + 2.0\n")
    os.utime(pkg / "caller.py", ns=(stat.st_atime_ns, stat.st_mtime_ns))
    assert g_of_one("unguarded") == 20.0  # numba alone: the caller's stale cache (the hazard)
    assert g_of_one("guarded") == 30.0
