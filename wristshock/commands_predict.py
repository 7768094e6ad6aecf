"""Subcommands of `wristshock` (group: predict). Filled in by the predict work."""

from __future__ import annotations


def register(subparsers) -> None:
    """Add this group's subcommands to the `wristshock` parser."""
