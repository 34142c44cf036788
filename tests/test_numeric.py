"""The numba cache folder follows the sources (fricjam._numeric._cache_dir)."""

import shutil

import numba

from fricjam import _numeric


def test_cache_folder_changes_with_any_source_file(tmp_path, monkeypatch):
    """Editing one file, even one that defines no kernel, moves the cache folder: a kernel
    cached against the old sources is never loaded again."""
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    root = tmp_path / "fricjam"
    shutil.copytree(_numeric.__file__.rsplit("/", 1)[0], root,
                    ignore=shutil.ignore_patterns("__pycache__"))
    before = _numeric._cache_dir(root)
    assert before.startswith(str(tmp_path / "cache" / "fricjam" / "numba-"))
    assert _numeric._cache_dir(root) == before
    minimize = root / "minimize.py"
    minimize.write_text(minimize.read_text() + "\n")
    assert _numeric._cache_dir(root) != before


def test_user_cache_folder_stands(monkeypatch):
    monkeypatch.setenv("NUMBA_CACHE_DIR", "/somewhere")
    assert _numeric._cache_dir() is None


def test_kernels_cache_in_the_chosen_folder():
    assert _numeric._CACHE_DIR is None or numba.config.CACHE_DIR == _numeric._CACHE_DIR
