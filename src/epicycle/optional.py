"""Optional dependencies, imported where they are first needed with an install hint."""

from __future__ import annotations

__all__ = ["load_h5py"]


def load_h5py(purpose: str = "HDF5 files"):
    """The ``h5py`` module, or ImportError saying how to install it (``purpose`` says what
    needed it)."""
    try:
        import h5py
    except ImportError:  # pragma: no cover - depends on the installation
        raise ImportError(f"{purpose} need h5py: pip install 'epicycle[io]'") from None
    return h5py
