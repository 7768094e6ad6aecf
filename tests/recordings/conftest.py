"""Fixtures of the recordings tests."""

import pytest

import recordings.chunks as chunks_module


@pytest.fixture
def count_decompressions(monkeypatch):
    """The chunks decompressed while the test runs: a list that each call of
    ``recordings.chunks.decompress`` appends its first argument to."""
    calls = []
    real = chunks_module.decompress

    def counting(*args, **kwargs):
        calls.append(args[0])
        return real(*args, **kwargs)

    monkeypatch.setattr(chunks_module, "decompress", counting)
    return calls
