"""Hands and objects authored by the warpgrasp project (see each folder's README.md)."""

from pathlib import Path

ASSETS_DIR = Path(__file__).resolve().parent
"""Folder holding ``hands/`` and ``objects/``."""
