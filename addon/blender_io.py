# SPDX-License-Identifier: GPL-3.0-or-later
"""bpy <-> numpy: read meshes, segmentations and colours from Blender objects, write the refined outputs.

The parts, each on its own concept:
- mesh_input.py: the mesh to refine (evaluated or base, Edit Mode's state included) as pipeline.MeshArrays, and
  what keeps it from being refined;
- label_input.py: the initial segmentation (SEGMENTATION_SOURCES) and the user's names of its labels;
- colour_input.py: colours from a colour attribute or an image (COLOUR_SOURCES);
- outputs.py: the curve object, vertex groups and face attribute a run writes, and what is read back from them.
Here their public names are gathered in one namespace: the panel, the properties, cut.py, cli.py and the tests
use them as `blender_io.<name>`.
"""
from .colour_input import COLOUR_SOURCES, face_colours_from, read_colours  # noqa: F401
from .label_input import (  # noqa: F401
    SEGMENTATION_SOURCES, curve_loops, curve_region_labels, read_face_labels, segment_names, vertex_group_weights)
from .mesh_input import (  # noqa: F401
    MESH_SOURCES, InputError, active_modifiers, mesh_description, mesh_problem, read_mesh, readable_mesh,
    select_elements)
from .outputs import (  # noqa: F401
    CURVE_COLOUR, GROUP_PREFIX, LABEL_ATTRIBUTE, MESH_TAG, OUTPUT_TAG, PREVIEW_COLOUR, RESULTS_TAG, base_mesh_labels,
    build_curve_data, build_material, check_writable, curve_radius, find_outputs, last_results, last_run_mesh,
    output_name, remove_outputs, set_curve_splines, world_points, write_outputs)
