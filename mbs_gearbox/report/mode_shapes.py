"""PNG of the first mode shapes of a reduced body (surface displacement magnitude)."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def plot_mode_shapes(
    body,
    path: str | Path,
    n_modes: int = 6,
    scale: float | None = None,
    title: str = "",
    shapes: np.ndarray | None = None,
    frequencies: np.ndarray | None = None,
    condition: str = "",
) -> Path:
    """Trisurf plots of the radiating surface deformed by the first modes.

    Parameters
    ----------
    body : mbs_gearbox.flex.reduced_body.ReducedBody
    path : PNG file to write
    n_modes : number of modes (panels)
    scale : deformation scale (m per unit mass-normalised amplitude); None -> 10 % of the body size
    shapes, frequencies : optional
        Kept-node displacements (3k, n) and frequencies [Hz] of the modes to draw (e.g. the mounted
        modes of :func:`mbs_gearbox.flex.checks.compare_frequencies`); default: the modes of
        (K_r, M_r), i.e. with the floating frame of interface 0 fixed.
    condition : str
        Boundary condition named in the title.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from scipy.linalg import eigh

    if shapes is None:
        w2, phi = eigh(body.stiffness_matrix, body.mass_matrix)
        hz = np.sqrt(np.abs(w2)) / (2 * np.pi)
        shapes = body.modes @ phi
        condition = condition or "frame of interface 0 fixed"
    else:
        hz = np.asarray(frequencies)
    n_modes = min(n_modes, len(hz))
    pos = body.positions
    tri = body.surface_trigs
    size = np.ptp(pos, axis=0).max()
    cols = min(3, n_modes)
    rows = int(np.ceil(n_modes / cols))
    fig = plt.figure(figsize=(4.8 * cols, 4.4 * rows), constrained_layout=True)
    for i in range(n_modes):
        u = shapes[:, i].reshape(-1, 3)
        amp = np.linalg.norm(u, axis=1)
        s = scale if scale is not None else 0.1 * size / max(amp.max(), 1e-300)
        p = pos + s * u
        ax = fig.add_subplot(rows, cols, i + 1, projection="3d")
        surf = ax.plot_trisurf(p[:, 0], p[:, 1], p[:, 2], triangles=tri, cmap="viridis", linewidth=0, antialiased=False)
        surf.set_array(amp[tri].mean(axis=1) / amp.max())
        surf.set_clim(0.0, 1.0)
        ax.set_title(f"mode {i + 1}: {hz[i]:.1f} Hz")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_zlabel("z [m]")
        ax.set_box_aspect(np.ptp(p, axis=0) + 1e-12)
        for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
            axis.set_major_locator(plt.MaxNLocator(4))
        fig.colorbar(surf, ax=ax, shrink=0.6, label="|u| / max |u| [-]")
    fig.suptitle(f"{title or 'Mode shapes of the reduced body'} ({condition})")
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
