"""Catalog models beyond the paper's planar 2R; importing this module registers them."""

from __future__ import annotations
