"""Gear physics: involute geometry (ISO 21771), ISO 6336-1 stiffness, loaded
tooth contact analysis (STE and mesh-stiffness tables), table I/O and the mesh
force law. Pure numpy/scipy."""

from .face_load import FaceLoad, face_load, face_slices, moment_harmonics, peak_line_load, slice_stiffness
from .involute import PairGeometry, inv, inv_inverse, pair_geometry
from .iso6336 import Iso6336Stiffness, iso6336_stiffness, theoretical_single_stiffness
from .ltca import (
    MeshTable,
    Modifications,
    beam_section_integrals,
    build_mesh_table,
    cantilever_compliance,
    lead_separation,
    pair_compliance,
    sliced_transmission_error,
    static_transmission_error,
)
from .mesh_force import (
    GearPose,
    elastic_force,
    equivalent_mass,
    force_components,
    generalized_forces,
    line_of_action_force,
    line_of_action_vectors,
    mesh_position,
    mesh_stiffness_matrix,
)
from .table_io import load_csv, load_npz, save_csv, save_npz, validate_table
from .worm import WormGeometry, worm_geometry, worm_line_of_action_vectors, worm_speed_sign

__all__ = [
    "FaceLoad",
    "face_load",
    "face_slices",
    "moment_harmonics",
    "peak_line_load",
    "slice_stiffness",
    "PairGeometry",
    "inv",
    "inv_inverse",
    "pair_geometry",
    "Iso6336Stiffness",
    "iso6336_stiffness",
    "theoretical_single_stiffness",
    "MeshTable",
    "Modifications",
    "build_mesh_table",
    "pair_compliance",
    "static_transmission_error",
    "sliced_transmission_error",
    "beam_section_integrals",
    "cantilever_compliance",
    "lead_separation",
    "load_csv",
    "load_npz",
    "save_csv",
    "save_npz",
    "validate_table",
    "GearPose",
    "elastic_force",
    "equivalent_mass",
    "force_components",
    "generalized_forces",
    "line_of_action_force",
    "line_of_action_vectors",
    "mesh_position",
    "mesh_stiffness_matrix",
    "WormGeometry",
    "worm_geometry",
    "worm_line_of_action_vectors",
    "worm_speed_sign",
]
