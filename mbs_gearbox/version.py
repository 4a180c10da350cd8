"""The version of mbs_gearbox (one place: the package, the cache keys and ``--version`` read it here)."""

__version__ = "0.1.0"
