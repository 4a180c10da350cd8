"""One-call reduction of parametric housings and shafts, cached by content hash."""

from __future__ import annotations

import hashlib
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

from .cache import cache_key, cached_body
from .geometry import HousingGeometry, ShaftGeometry
from .hcb import Interface
from .mesh import FEModel, mesh_housing, mesh_shaft
from .reduced_body import ReducedBody, build_reduced_body
from .shell import SplitShellGeometry, mesh_split_shell
from .step import StepHousing


def housing_interfaces(
    geom: HousingGeometry, kind: str = "RBE2", kinds: Mapping[str, str] | None = None
) -> list[Interface]:
    """Bores first (the first bore carries the floating frame), then mounts; centres at the
    bearing-seat centres and mount points.

    ``kind`` couples every interface, ``kinds`` (interface name such as 'bore_b1' or 'mount_f1' ->
    'RBE2'/'RBE3') overrides it per interface; an unknown name is a ValueError.
    """
    kinds = dict(kinds or {})
    unknown = sorted(set(kinds) - set(geom.interface_names))
    if unknown:
        raise ValueError(f"kinds: no interface named {unknown}; the housing's interfaces: {list(geom.interface_names)}")
    return [Interface(b.face_name, kinds.get(b.face_name, kind), b.centre) for b in geom.bores] + [
        Interface(m.face_name, kinds.get(m.face_name, kind), m.position) for m in geom.mounts
    ]


def shaft_interfaces(
    geom: ShaftGeometry, kind: str = "RBE2", kinds: Mapping[str, str] | None = None
) -> list[Interface]:
    """One interface per seat, centred on the axis at the seat middle; ``kinds`` (seat face name -> 'RBE2'/'RBE3')
    overrides ``kind`` per seat."""
    kinds = dict(kinds or {})
    unknown = sorted(set(kinds) - {s.face_name for s in geom.seats})
    if unknown:
        raise ValueError(f"kinds: no seat named {unknown}; the shaft's seats: {[s.face_name for s in geom.seats]}")
    return [
        Interface(s.face_name, kinds.get(s.face_name, kind), (s.start + 0.5 * s.width, 0.0, 0.0)) for s in geom.seats
    ]


def _reduce(geom, mesher, interfaces, n_modes, f_cutoff, marker_nodes, use_cache, directory):
    def build() -> ReducedBody:
        return build_reduced_body(
            mesher(geom), interfaces, n_modes=n_modes, f_cutoff=f_cutoff, marker_nodes=marker_nodes
        )[0]

    if not use_cache:
        return build(), False
    key = cache_key(
        geometry=geom,
        element_size=geom.element_size,
        interfaces=list(interfaces),
        n_modes=n_modes,
        f_cutoff=f_cutoff,
        marker_nodes=marker_nodes,
    )
    return cached_body(key, build, Path(directory) if directory else None)


def reduce_housing(
    geom: HousingGeometry,
    n_modes: int | None = None,
    f_cutoff: float | None = None,
    kind: str = "RBE2",
    marker_nodes: int = 6,
    use_cache: bool = True,
    directory: str | Path | None = None,
    kinds: Mapping[str, str] | None = None,
) -> tuple[ReducedBody, bool]:
    """Mesh, reduce and cache a housing; returns (body, cache_hit). ``kind``/``kinds``: coupling of all /
    of single interfaces (:func:`housing_interfaces`); the cache key holds every interface's kind."""
    return _reduce(
        geom, mesh_housing, housing_interfaces(geom, kind, kinds), n_modes, f_cutoff, marker_nodes, use_cache, directory
    )


def reduce_shaft(
    geom: ShaftGeometry,
    n_modes: int | None = None,
    f_cutoff: float | None = None,
    kind: str = "RBE2",
    marker_nodes: int = 6,
    use_cache: bool = True,
    directory: str | Path | None = None,
    kinds: Mapping[str, str] | None = None,
) -> tuple[ReducedBody, bool]:
    """Mesh, reduce and cache a shaft; returns (body, cache_hit). ``kinds``: coupling per seat
    (:func:`shaft_interfaces`)."""
    return _reduce(
        geom, mesh_shaft, shaft_interfaces(geom, kind, kinds), n_modes, f_cutoff, marker_nodes, use_cache, directory
    )


def file_sha256(path: str | Path) -> str:
    """SHA-256 of a file's bytes (read in 1 MiB blocks)."""
    h = hashlib.sha256()
    with Path(path).open("rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def reduce_imported(
    load: Callable[[], FEModel],
    files: Sequence[str | Path],
    interfaces: Sequence[Interface],
    n_modes: int | None = None,
    f_cutoff: float | None = None,
    marker_nodes: int = 6,
    settings: Mapping[str, Any] | None = None,
    use_cache: bool = True,
    directory: str | Path | None = None,
) -> tuple[ReducedBody, bool]:
    """Reduce an imported FE model (built by ``load`` only on a cache miss) and cache it.

    The key holds the SHA-256 of the contents of ``files`` (not their names or dates), the interfaces,
    the mode selection and ``settings`` (everything else ``load`` depends on: units, placement,
    node-set names, measurement points).
    """

    def build() -> ReducedBody:
        return build_reduced_body(load(), interfaces, n_modes=n_modes, f_cutoff=f_cutoff, marker_nodes=marker_nodes)[0]

    if not use_cache:
        return build(), False
    key = cache_key(
        files=[file_sha256(f) for f in files],
        settings=dict(settings or {}),
        interfaces=list(interfaces),
        n_modes=n_modes,
        f_cutoff=f_cutoff,
        marker_nodes=marker_nodes,
    )
    return cached_body(key, build, Path(directory) if directory else None)


def reduce_step(
    housing: StepHousing,
    n_modes: int | None = None,
    f_cutoff: float | None = None,
    kind: str = "RBE2",
    kinds: Mapping[str, str] | None = None,
    marker_nodes: int = 6,
    use_cache: bool = True,
    directory: str | Path | None = None,
) -> tuple[ReducedBody, bool]:
    """Mesh (on a cache miss), reduce and cache a STEP housing; the key holds the SHA-256 of the STEP
    file's contents and every setting of ``housing`` (:attr:`StepHousing.settings`)."""
    return reduce_imported(
        housing.load,
        [housing.file],
        housing.interfaces(kind, kinds),
        n_modes=n_modes,
        f_cutoff=f_cutoff,
        marker_nodes=marker_nodes,
        settings=housing.settings,
        use_cache=use_cache,
        directory=directory,
    )


def reduce_shell(
    geom: SplitShellGeometry,
    n_modes: int | None = None,
    f_cutoff: float | None = None,
    kind: str = "RBE2",
    kinds: Mapping[str, str] | None = None,
    marker_nodes: int = 6,
    use_cache: bool = True,
    directory: str | Path | None = None,
) -> tuple[ReducedBody, bool]:
    """Mesh, join, reduce and cache a two-part shell; the key holds the whole geometry (bolts, joint)."""

    def mesher(g: SplitShellGeometry) -> FEModel:
        return mesh_split_shell(g).model

    return _reduce(geom, mesher, geom.interfaces(kind, kinds), n_modes, f_cutoff, marker_nodes, use_cache, directory)
