"""The moorings' group of the results file: the static equilibrium and the lines' linearised
stiffness about it (the frequency domain adds it like a connector's stiffness).

Layout (every dataset has a ``units`` attribute)::

    moorings/dof_names, offset (n,), stiffness (n, n)   attrs input_hash
    mooring_dynamics/omega (nw,), stiffness (nw, n, n), damping (nw, n, n)
                                                        attrs input_hash, amplitude

``mooring_dynamics`` holds the lines' dynamic stiffness K_dyn(omega) and damping B_dyn(omega)
on the main database's frequencies (:mod:`simcat.timedomain.mooring_dynamics`).
"""

from __future__ import annotations

import h5py
import numpy as np

from .h5 import read_strings, replace_group, write_dataset


def write_moorings(root: h5py.Group, dof_names: tuple[str, ...], offset: np.ndarray,
                   stiffness: np.ndarray) -> h5py.Group:
    """Write the group ``moorings`` of ``root`` (replacing an existing one) and return it."""
    g = replace_group(root, "moorings")
    write_dataset(g, "dof_names", list(dof_names), "")
    write_dataset(g, "offset", np.asarray(offset, dtype=float), "m, rad (by DOF)")
    write_dataset(g, "stiffness", np.asarray(stiffness, dtype=float), "N/m, N, N m/rad (by DOF pair)")
    return g


def read_moorings(root: h5py.Group) -> tuple[tuple[str, ...], np.ndarray, np.ndarray]:
    """(dof_names, offset (n,), stiffness (n, n)) of the group ``moorings`` of ``root``."""
    g = root["moorings"]
    return tuple(read_strings(g["dof_names"])), np.asarray(g["offset"]), np.asarray(g["stiffness"])


def write_mooring_dynamics(root: h5py.Group, omega: np.ndarray, stiffness: np.ndarray,
                           damping: np.ndarray, amplitude: float) -> h5py.Group:
    """Write the group ``mooring_dynamics`` of ``root`` (replacing an existing one) and return
    it."""
    g = replace_group(root, "mooring_dynamics")
    write_dataset(g, "omega", np.asarray(omega, dtype=float), "rad/s")
    write_dataset(g, "stiffness", np.asarray(stiffness, dtype=float), "N/m, N, N m/rad (by DOF pair)")
    write_dataset(g, "damping", np.asarray(damping, dtype=float), "kg/s, kg m/s, kg m^2/s (by DOF pair)")
    g.attrs["amplitude"] = float(amplitude)
    return g


def read_mooring_dynamics(root: h5py.Group) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """(omega (nw,), stiffness (nw, n, n), damping (nw, n, n), amplitude [m]) of the group
    ``mooring_dynamics`` of ``root``."""
    g = root["mooring_dynamics"]
    return (np.asarray(g["omega"]), np.asarray(g["stiffness"]), np.asarray(g["damping"]),
            float(g.attrs["amplitude"]))
