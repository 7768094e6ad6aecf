"""Atomic writes and checksums."""

import hashlib

import pytest

from recordings.files import atomic_path, sha256_file, write_text_atomic


def test_checksum_matches_hashlib(tmp_path):
    data = bytes(range(256)) * 10_000  # several read blocks
    path = tmp_path / "x.bin"
    path.write_bytes(data)
    assert sha256_file(path) == hashlib.sha256(data).hexdigest()


def test_failed_write_leaves_the_old_file_and_no_temporary(tmp_path):
    path = tmp_path / "model.json"
    path.write_text("old")
    with pytest.raises(RuntimeError, match="boom"):
        with atomic_path(path) as tmp:
            tmp.write_text("half")
            raise RuntimeError("boom")
    assert path.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["model.json"]


def test_write_replaces_and_keeps_the_suffix(tmp_path):
    path = tmp_path / "sub" / "fig.png"
    with atomic_path(path) as tmp:
        assert tmp.suffix == ".png" and tmp.parent == path.parent
        tmp.write_bytes(b"png")
    assert path.read_bytes() == b"png"
    write_text_atomic(tmp_path / "a.txt", "text")
    assert (tmp_path / "a.txt").read_text() == "text"
